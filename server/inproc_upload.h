// UploadInProcess: sends a whole blob to a server::Federation in this process the way a
// robot's session does over the wire (UPLOAD_BEGIN, then UPLOAD_CHUNKs of
// begin.chunk_size_bytes from each durable offset the federation answers), for the
// callers that run a federation without sockets: the experiment's inproc transport and
// the nav adaptation's cluster round.
//
// Thread-safety: as Federation's BeginUpload / AppendChunk (one upload per robot at a time).
#ifndef FEDEC_SERVER_INPROC_UPLOAD_H_
#define FEDEC_SERVER_INPROC_UPLOAD_H_

#include <cstdint>
#include <string_view>

#include "common/base/statusor.h"
#include "proto_bin/message.h"
#include "server/federation.h"

namespace fedec::server {

// The blob's size once the last chunk is committed; the federation's error otherwise
// (e.g. REJECTED_UPDATE on the last chunk).
StatusOr<uint64_t> UploadInProcess(Federation& federation, const proto::UploadBegin& begin,
                                   std::string_view blob);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_INPROC_UPLOAD_H_
