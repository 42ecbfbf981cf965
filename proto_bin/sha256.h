// SHA-256 (FIPS 180-4) of blobs, chunks and files: the digest an upload declares and the
// server checks at its commit, and the body digest inside every weight blob. Computed by
// OpenSSL's libcrypto, whose code uses the CPU's SHA instructions where it has them
// (x86 SHA-NI, ARMv8 SHA2) and picks them at run time; libsodium, which does the rest of
// the cryptography, has only a portable C SHA-256, several times slower on such CPUs
// (docs/fleet.md). The digest is the same either way: the tests check the FIPS vectors.
//
// Thread-safety: Sha256Of is thread-safe; a Sha256Hasher is used by one thread at a time.
#ifndef FEDEC_PROTO_BIN_SHA256_H_
#define FEDEC_PROTO_BIN_SHA256_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>

namespace fedec::proto {

using Sha256 = std::array<uint8_t, 32>;

// An incremental SHA-256: Update any number of times, then Finish once.
class Sha256Hasher {
 public:
  Sha256Hasher();
  ~Sha256Hasher();
  Sha256Hasher(Sha256Hasher&&) noexcept;
  Sha256Hasher& operator=(Sha256Hasher&&) noexcept;

  void Update(const void* data, size_t bytes);
  void Update(std::string_view bytes) { Update(bytes.data(), bytes.size()); }
  // The digest of everything given to Update. The hasher starts over after it.
  Sha256 Finish();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

Sha256 Sha256Of(std::string_view bytes);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_SHA256_H_
