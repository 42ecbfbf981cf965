// BlobStreamDecoder: decodes a weight blob (blob_format.h) from its bytes in the order
// they arrive, a piece at a time, handing each tensor to the caller as soon as its record
// is complete, so that a server can decode and check an upload while it is still on the
// wire and has little left to do after the last chunk.
//
// It accepts exactly the blobs DecodeBlob accepts (the header, record and tensor checks are
// DecodeBlob's own, blob_format.h), with the same caps: the body is inflated incrementally
// (zlib), never past raw_body_len, and a compressed body must be one zlib stream ending at
// the blob's last byte; the body's SHA-256 is computed as it is produced and checked by
// Finish, after every tensor has been handed out. A caller must therefore treat the tensors
// as unverified until Finish returns OK. The errors name the same fields as DecodeBlob's,
// though for a corrupt blob a record error may come before the checksum error that
// DecodeBlob would report first.
//
// Memory: the inflated bytes of at most one record (plus a 256 KiB inflate buffer) are
// held; tensors are not kept once handed out.
//
// Thread-safety: not thread-safe; one feeder.
#ifndef FEDEC_PROTO_BIN_BLOB_STREAM_H_
#define FEDEC_PROTO_BIN_BLOB_STREAM_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>

#include "common/base/status.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/sha256.h"

namespace fedec::proto {

class BlobStreamDecoder {
 public:
  // Called with each decoded tensor, in blob order; an error stops the decoding.
  using TensorSink = std::function<Status(size_t index, const BlobTensorInfo& info,
                                          tensor::NamedTensor tensor)>;

  // A decoder for a blob of `blob_bytes` bytes in all.
  BlobStreamDecoder(uint64_t blob_bytes, TensorSink sink, BlobDecodeOptions options = {});
  ~BlobStreamDecoder();
  BlobStreamDecoder(const BlobStreamDecoder&) = delete;
  BlobStreamDecoder& operator=(const BlobStreamDecoder&) = delete;

  // The blob's next bytes. INVALID_ARGUMENT (RESOURCE_EXHAUSTED for caps) for a blob that
  // DecodeBlob would refuse, or more bytes than blob_bytes; the first error sticks.
  Status Feed(std::string_view bytes);
  // After the last byte: every byte there, the body complete, its SHA-256 matching.
  Status Finish();

  // The header, once the first 64 bytes have been fed.
  const std::optional<BlobHeader>& header() const { return header_; }
  uint64_t fed_bytes() const { return fed_; }

 private:
  Status FeedBody(std::string_view stored);
  Status Inflate(std::string_view stored);
  Status TakeBody(std::string_view body);
  Status ParseRecords();
  Status Fail(Status s);

  uint64_t blob_bytes_;
  TensorSink sink_;
  BlobDecodeOptions options_;
  Status error_;
  uint64_t fed_ = 0;
  std::string header_bytes_;
  std::optional<BlobHeader> header_;
  struct Zlib;
  std::unique_ptr<Zlib> zlib_;  // For a compressed body.
  bool zlib_done_ = false;
  Sha256Hasher sha_;  // Of the raw body.
  uint64_t body_bytes_ = 0;  // Produced so far.
  std::string pending_;      // Body bytes not parsed yet, from pending_at_.
  size_t pending_at_ = 0;
  std::optional<uint32_t> tensor_count_;
  size_t tensors_done_ = 0;
  uint64_t elements_ = 0;
  std::unordered_set<std::string> names_;
};

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_BLOB_STREAM_H_
