// Weight-blob files: a ModelState saved as one weight blob (blob_format.h), written
// atomically (write, fsync, rename, fsync the directory) so that a crash leaves the old
// file or the new one.
//
// Thread-safety: thread-safe functions.
#ifndef FEDEC_PROTO_BIN_BLOB_FILE_H_
#define FEDEC_PROTO_BIN_BLOB_FILE_H_

#include <string>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "proto_bin/blob_format.h"

namespace fedec::proto {

Status WriteBlobFile(const std::string& path, const tensor::ModelState& state,
                     BlobKind kind = BlobKind::kFull, uint64_t base_round = 0,
                     const BlobEncodeOptions& options = {});

// Reads and decodes a blob file; errors name the path.
StatusOr<Blob> ReadBlob(const std::string& path, const BlobDecodeOptions& options = {});
// The model a blob file holds (any kind).
StatusOr<tensor::ModelState> ReadBlobFile(const std::string& path,
                                          const BlobDecodeOptions& options = {});

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_BLOB_FILE_H_
