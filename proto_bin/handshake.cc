#include "proto_bin/handshake.h"

#include <sodium.h>

#include "common/base/check.h"
#include "proto_bin/byte_io.h"

namespace fedec::proto {
namespace {

constexpr char kKdfContext[crypto_kdf_CONTEXTBYTES + 1] = "fedec_hs";
constexpr uint64_t kMacSubkey = 1;
constexpr uint64_t kSessionSubkey = 2;
static_assert(crypto_auth_BYTES == 32 && crypto_auth_KEYBYTES == 32);
static_assert(crypto_kdf_KEYBYTES == 32);

std::array<uint8_t, 32> Subkey(const Psk& psk, uint64_t id) {
  EnsureSodium();
  std::array<uint8_t, 32> key{};
  CHECK_EQ(crypto_kdf_derive_from_key(key.data(), key.size(), id, kKdfContext, psk.data()), 0);
  return key;
}

Proof Mac(const Psk& psk, std::string_view label, const HandshakeTranscript& transcript) {
  std::array<uint8_t, 32> key = Subkey(psk, kMacSubkey);
  std::string input(label);
  input += transcript.Bytes();
  Proof proof{};
  crypto_auth(proof.data(), reinterpret_cast<const unsigned char*>(input.data()), input.size(),
              key.data());
  sodium_memzero(key.data(), key.size());
  return proof;
}

}  // namespace

std::string HandshakeTranscript::Bytes() const {
  CHECK(IsValidRobotId(robot_id)) << robot_id;
  std::string out = "fedec-hs-v1";
  ByteWriter w(&out);
  w.U8(version);
  w.U8(static_cast<uint8_t>(robot_id.size()));
  w.Bytes(robot_id);
  w.Bytes(std::string_view(reinterpret_cast<const char*>(client_nonce.data()), 32));
  w.Bytes(std::string_view(reinterpret_cast<const char*>(server_nonce.data()), 32));
  return out;
}

Nonce RandomNonce() {
  EnsureSodium();
  Nonce n{};
  randombytes_buf(n.data(), n.size());
  return n;
}

Psk RandomPsk() {
  EnsureSodium();
  Psk k{};
  crypto_kdf_keygen(k.data());
  return k;
}

Proof ClientProof(const Psk& psk, const HandshakeTranscript& t) { return Mac(psk, "client", t); }
Proof ServerProof(const Psk& psk, const HandshakeTranscript& t) { return Mac(psk, "server", t); }

bool ProofsEqual(const Proof& a, const Proof& b) {
  EnsureSodium();
  return crypto_verify_32(a.data(), b.data()) == 0;
}

SessionKeys DeriveSessionKeys(const Psk& psk, const HandshakeTranscript& transcript) {
  std::array<uint8_t, 32> key = Subkey(psk, kSessionSubkey);
  std::string input = "keys" + transcript.Bytes();
  std::array<uint8_t, 64> both{};
  CHECK_EQ(crypto_generichash(both.data(), both.size(),
                              reinterpret_cast<const unsigned char*>(input.data()), input.size(),
                              key.data(), key.size()),
           0);
  sodium_memzero(key.data(), key.size());
  SessionKeys keys;
  std::copy(both.begin(), both.begin() + 32, keys.robot_to_server.begin());
  std::copy(both.begin() + 32, both.end(), keys.server_to_robot.begin());
  sodium_memzero(both.data(), both.size());
  return keys;
}

}  // namespace fedec::proto
