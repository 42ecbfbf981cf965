// FrameCipher: the authenticated encryption of post-handshake frames, one direction of a
// session (PROTOCOL.md §4.3). Built on libsodium's XChaCha20-Poly1305-IETF AEAD; no
// primitive is implemented here.
//
// Each direction has its own 32-byte key (derived in the handshake) and a frame counter
// starting at 0. The nonce of frame n is n as u64 LE followed by 16 zero bytes, and the
// 16-byte frame header is the associated data, so a frame replayed, reordered, dropped,
// moved to another session or direction, or altered in header, payload or tag fails to
// open. A failed Open leaves the cipher failed for good: the stream cannot be resynced.
//
// Thread-safety: not thread-safe; one sender and one receiver each own one.
#ifndef FEDEC_PROTO_BIN_FRAME_CIPHER_H_
#define FEDEC_PROTO_BIN_FRAME_CIPHER_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/statusor.h"

namespace fedec::proto {

using SessionKey = std::array<uint8_t, 32>;

// Initialises libsodium once per process (thread-safe; CHECK-fails if it cannot).
void EnsureSodium();

class FrameCipher {
 public:
  explicit FrameCipher(const SessionKey& key);
  ~FrameCipher();
  FrameCipher(const FrameCipher&) = delete;
  FrameCipher& operator=(const FrameCipher&) = delete;

  // Appends ciphertext || tag of `plaintext` (plaintext.size() + 16 bytes) to `out`.
  void Seal(std::string_view header, std::string_view plaintext, std::string* out);
  // The plaintext of `payload` (ciphertext || tag) sealed with `header`, or
  // UNAUTHENTICATED naming the frame counter.
  StatusOr<std::string> Open(std::string_view header, std::string_view payload);

  uint64_t frames() const { return counter_; }

 private:
  SessionKey key_;
  uint64_t counter_ = 0;
  bool failed_ = false;
};

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_FRAME_CIPHER_H_
