#include "proto_bin/frame_cipher.h"

#include <sodium.h>

#include "common/base/check.h"
#include "fmt/format.h"

namespace fedec::proto {
namespace {

static_assert(crypto_aead_xchacha20poly1305_ietf_KEYBYTES == 32);
static_assert(crypto_aead_xchacha20poly1305_ietf_ABYTES == 16);
static_assert(crypto_aead_xchacha20poly1305_ietf_NPUBBYTES == 24);

std::array<unsigned char, 24> NonceFor(uint64_t counter) {
  std::array<unsigned char, 24> nonce{};
  for (int i = 0; i < 8; ++i) nonce[i] = static_cast<unsigned char>(counter >> (8 * i));
  return nonce;
}

const unsigned char* U(std::string_view s) {
  return reinterpret_cast<const unsigned char*>(s.data());
}

}  // namespace

void EnsureSodium() {
  static const int rc = sodium_init();
  CHECK(rc >= 0) << "sodium_init failed";
}

FrameCipher::FrameCipher(const SessionKey& key) : key_(key) { EnsureSodium(); }

FrameCipher::~FrameCipher() { sodium_memzero(key_.data(), key_.size()); }

void FrameCipher::Seal(std::string_view header, std::string_view plaintext, std::string* out) {
  CHECK(counter_ != UINT64_MAX) << "frame counter exhausted";
  const size_t start = out->size();
  out->resize(start + plaintext.size() + crypto_aead_xchacha20poly1305_ietf_ABYTES);
  unsigned long long written = 0;
  auto nonce = NonceFor(counter_++);
  crypto_aead_xchacha20poly1305_ietf_encrypt(
      reinterpret_cast<unsigned char*>(out->data() + start), &written, U(plaintext),
      plaintext.size(), U(header), header.size(), nullptr, nonce.data(), key_.data());
  CHECK_EQ(written, plaintext.size() + crypto_aead_xchacha20poly1305_ietf_ABYTES);
}

StatusOr<std::string> FrameCipher::Open(std::string_view header, std::string_view payload) {
  if (failed_) return UnauthenticatedError("frame cipher: stream already failed authentication");
  if (payload.size() < crypto_aead_xchacha20poly1305_ietf_ABYTES) {
    failed_ = true;
    return UnauthenticatedError(fmt::format("frame {}: payload of {} bytes has no room for a tag",
                                            counter_, payload.size()));
  }
  std::string plain(payload.size() - crypto_aead_xchacha20poly1305_ietf_ABYTES, '\0');
  unsigned long long written = 0;
  auto nonce = NonceFor(counter_);
  int rc = crypto_aead_xchacha20poly1305_ietf_decrypt(
      reinterpret_cast<unsigned char*>(plain.data()), &written, nullptr, U(payload),
      payload.size(), U(header), header.size(), nonce.data(), key_.data());
  if (rc != 0) {
    failed_ = true;
    return UnauthenticatedError(fmt::format(
        "frame {}: authentication tag does not verify (altered, replayed, reordered or "
        "wrong key)",
        counter_));
  }
  ++counter_;
  return plain;
}

}  // namespace fedec::proto
