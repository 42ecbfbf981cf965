#include "proto_bin/sha256.h"

#include <openssl/evp.h>

#include "common/base/check.h"

namespace fedec::proto {

// EVP is OpenSSL 3's interface (SHA256_Init and its kin are deprecated). Its calls fail
// only on allocation failure or a library without SHA-256: both are bugs of the build or
// the machine, not input, hence CHECK.
struct Sha256Hasher::Context {
  Context() : ctx(EVP_MD_CTX_new()) {
    CHECK(ctx != nullptr) << "EVP_MD_CTX_new failed";
    Reset();
  }
  ~Context() { EVP_MD_CTX_free(ctx); }
  void Reset() { CHECK_EQ(EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr), 1); }
  EVP_MD_CTX* ctx;
};

Sha256Hasher::Sha256Hasher() : context_(std::make_unique<Context>()) {}
Sha256Hasher::~Sha256Hasher() = default;
Sha256Hasher::Sha256Hasher(Sha256Hasher&&) noexcept = default;
Sha256Hasher& Sha256Hasher::operator=(Sha256Hasher&&) noexcept = default;

void Sha256Hasher::Update(const void* data, size_t bytes) {
  CHECK(context_ != nullptr) << "Update on a moved-from Sha256Hasher";
  if (bytes == 0) return;
  CHECK_EQ(EVP_DigestUpdate(context_->ctx, data, bytes), 1);
}

Sha256 Sha256Hasher::Finish() {
  CHECK(context_ != nullptr) << "Finish on a moved-from Sha256Hasher";
  Sha256 out{};
  unsigned int length = 0;
  CHECK_EQ(EVP_DigestFinal_ex(context_->ctx, out.data(), &length), 1);
  CHECK_EQ(length, out.size());
  context_->Reset();
  return out;
}

Sha256 Sha256Of(std::string_view bytes) {
  Sha256Hasher hasher;
  hasher.Update(bytes);
  return hasher.Finish();
}

}  // namespace fedec::proto
