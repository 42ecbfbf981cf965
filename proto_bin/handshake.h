// Handshake: the cryptographic half of the fedec handshake (PROTOCOL.md §4), as pure
// functions over libsodium primitives (crypto_kdf, crypto_auth = HMAC-SHA-512-256,
// crypto_generichash = keyed BLAKE2b, crypto_verify_32); nothing is hand-rolled.
//
//   robot  -> HELLO{robot_id, client_nonce}
//   server -> CHALLENGE{version, server_nonce}        (after looking up robot_id's key)
//   robot  -> AUTH{client_proof}
//   server -> AUTH_OK{server_proof}                   (after verifying client_proof)
//
// transcript  = "fedec-hs-v1" || version || u8 len(robot_id) || robot_id || nc || ns
// mac_key     = crypto_kdf_derive_from_key(32, 1, "fedec_hs", psk)
// session_key = crypto_kdf_derive_from_key(32, 2, "fedec_hs", psk)
// client_proof = crypto_auth(mac_key, "client" || transcript)
// server_proof = crypto_auth(mac_key, "server" || transcript)
// keys (64 B)  = crypto_generichash(session_key, "keys" || transcript);
//                robot→server = bytes 0..31, server→robot = bytes 32..63
//
// Both proofs cover both fresh nonces, so neither can be replayed into another session,
// and the robot's id, so a key only ever proves the identity it was issued for.
//
// Thread-safety: pure functions (RandomNonce uses libsodium's thread-safe randombytes).
#ifndef FEDEC_PROTO_BIN_HANDSHAKE_H_
#define FEDEC_PROTO_BIN_HANDSHAKE_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "proto_bin/frame_cipher.h"
#include "proto_bin/message.h"

namespace fedec::proto {

using Psk = std::array<uint8_t, 32>;  // A robot's pre-shared key (fedec keygen).

struct SessionKeys {
  SessionKey robot_to_server{};
  SessionKey server_to_robot{};
};

// The inputs both sides agree on once HELLO and CHALLENGE are exchanged.
struct HandshakeTranscript {
  uint8_t version = kProtocolVersion;
  std::string robot_id;
  Nonce client_nonce{};
  Nonce server_nonce{};
  std::string Bytes() const;
};

Nonce RandomNonce();
Psk RandomPsk();

Proof ClientProof(const Psk& psk, const HandshakeTranscript& transcript);
Proof ServerProof(const Psk& psk, const HandshakeTranscript& transcript);
// Constant-time comparison.
bool ProofsEqual(const Proof& a, const Proof& b);
SessionKeys DeriveSessionKeys(const Psk& psk, const HandshakeTranscript& transcript);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_HANDSHAKE_H_
