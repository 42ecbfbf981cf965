// Upload: the robot's half of a resumable upload (PROTOCOL.md §5) over an authenticated
// session, so that the robot daemon sends a weight blob without handling chunks, offsets
// or acknowledgements itself.
//
// SendUpload sends UPLOAD_BEGIN, learns from the server's CHUNK_ACK how many bytes it
// already holds durably, and sends the rest in chunks of begin.chunk_size_bytes, one at a
// time, waiting for each chunk's ACK before the next (stop-and-wait: after a reset the
// robot re-sends at most the one chunk in flight). It succeeds when the server acknowledges
// durable_bytes == total_bytes. The robot keeps the blob until then.
//
// Thread-safety: uses the session from the calling thread only.
#ifndef FEDEC_PROTO_BIN_UPLOAD_H_
#define FEDEC_PROTO_BIN_UPLOAD_H_

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"
#include "proto_bin/message.h"
#include "proto_bin/session.h"

namespace fedec::proto {

inline constexpr uint32_t kDefaultChunkBytes = 1024 * 1024;

// An UPLOAD_BEGIN describing `blob` (its size and SHA-256).
// REQUIRES: IsValidRobotId(robot_id), embedding.size() <= kMaxEmbeddingFloats,
// 0 < chunk_size_bytes <= kMaxChunkBytes.
UploadBegin MakeUploadBegin(uint64_t round, const std::string& robot_id, uint64_t num_samples,
                            std::vector<float> embedding, std::string_view blob,
                            uint32_t chunk_size_bytes = kDefaultChunkBytes);

struct UploadResult {
  uint64_t resumed_from_bytes = 0;  // What the server already held at UPLOAD_BEGIN.
  uint64_t sent_bytes = 0;          // Chunk bytes sent on this connection.
};

// Called after every ACK with the durable byte count.
using UploadProgressFn = std::function<void(uint64_t durable_bytes, uint64_t total_bytes)>;

// Runs the upload. An ERROR from the server becomes its Status (STALE_ROUND ->
// FAILED_PRECONDITION, REJECTED_UPDATE -> INVALID_ARGUMENT, BUSY/ERR_INTERNAL ->
// UNAVAILABLE, ...); an ACK that contradicts the upload (wrong round, going backwards, past
// the end) aborts the session with ERR_PROTOCOL. REQUIRES: begin describes `blob`.
StatusOr<UploadResult> SendUpload(Session& session, const UploadBegin& begin, std::string_view blob,
                                  const UploadProgressFn& progress = nullptr);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_UPLOAD_H_
