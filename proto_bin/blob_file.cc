#include "proto_bin/blob_file.h"

#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::proto {

Status WriteBlobFile(const std::string& path, const tensor::ModelState& state, BlobKind kind,
                     uint64_t base_round, const BlobEncodeOptions& options) {
  Status s = state.CheckWellFormed();
  if (!s.ok()) return s.WithContext(fmt::format("writing blob {}", path));
  return base::WriteFileAtomically(path, EncodeBlob(state, kind, base_round, options));
}

StatusOr<Blob> ReadBlob(const std::string& path, const BlobDecodeOptions& options) {
  ASSIGN_OR_RETURN(std::string bytes,
                   base::ReadFileCapped(path, options.max_raw_body_bytes + kBlobHeaderBytes));
  StatusOr<Blob> blob = DecodeBlob(bytes, options);
  if (!blob.ok()) return blob.status().WithContext(fmt::format("reading blob {}", path));
  return blob;
}

StatusOr<tensor::ModelState> ReadBlobFile(const std::string& path,
                                          const BlobDecodeOptions& options) {
  ASSIGN_OR_RETURN(Blob blob, ReadBlob(path, options));
  return std::move(blob.state);
}

}  // namespace fedec::proto
