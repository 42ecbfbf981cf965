#include "server/inproc_upload.h"

#include <string>

namespace fedec::server {

StatusOr<uint64_t> UploadInProcess(Federation& federation, const proto::UploadBegin& begin,
                                   std::string_view blob) {
  ASSIGN_OR_RETURN(int64_t offset, federation.BeginUpload(begin.robot_id, begin));
  while (offset < static_cast<int64_t>(blob.size())) {
    proto::UploadChunk chunk;
    chunk.round = begin.round;
    chunk.offset = static_cast<uint64_t>(offset);
    chunk.bytes = std::string(blob.substr(static_cast<size_t>(offset), begin.chunk_size_bytes));
    ASSIGN_OR_RETURN(offset, federation.AppendChunk(begin.robot_id, chunk));
  }
  return blob.size();
}

}  // namespace fedec::server
