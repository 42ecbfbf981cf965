// Upload: the robot's half of a resumable upload (PROTOCOL.md §5) over an authenticated
// session, so that the robot daemon sends a weight blob without handling chunks, offsets
// or acknowledgements itself.
//
// SendUpload sends UPLOAD_BEGIN, learns from the server's CHUNK_ACK how many bytes it
// already holds durably, and sends the rest in chunks of begin.chunk_size_bytes with a
// window: up to window_chunks chunks are on the wire ahead of their ACK, so the link does
// not idle for a round trip and the server's fsync after every chunk (stop-and-wait, a
// window of 1, idles it once per chunk). The server acknowledges chunks in order, each with
// the end offset of that chunk; any other ACK aborts the session. After a reset the robot
// reconnects and resumes from the server's durable offset, re-sending at most the window.
// It succeeds when the server acknowledges durable_bytes == total_bytes. The robot keeps
// the blob until then.
//
// Thread-safety: uses the session from the calling thread only.
#ifndef FEDEC_PROTO_BIN_UPLOAD_H_
#define FEDEC_PROTO_BIN_UPLOAD_H_

#include <chrono>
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
// Four 1 MiB chunks cover a round trip plus an fsync up to ~2.8 s at 12 Mbit/s, and keep
// what a reset can cost (the window, re-sent) under 3 s of that link.
inline constexpr int kDefaultWindowChunks = 4;

// An UPLOAD_BEGIN describing `blob` (its size and SHA-256).
// REQUIRES: IsValidRobotId(robot_id), embedding.size() <= kMaxEmbeddingFloats,
// 0 < chunk_size_bytes <= kMaxChunkBytes.
UploadBegin MakeUploadBegin(uint64_t round, const std::string& robot_id, uint64_t num_samples,
                            std::vector<float> embedding, std::string_view blob,
                            uint32_t chunk_size_bytes = kDefaultChunkBytes);

struct UploadResult {
  uint64_t resumed_from_bytes = 0;  // What the server already held at UPLOAD_BEGIN.
  uint64_t sent_bytes = 0;          // Chunk bytes sent on this connection.
  // From UPLOAD_BEGIN sent to the last chunk handed to the socket (the rest, to the last
  // ACK, is the last chunk's flight and the server's commit).
  std::chrono::nanoseconds sending{0};
  // Time spent waiting for an ACK with the window full while bytes were left to send:
  // the link idle for want of a wider window (0 when the ACKs keep up).
  std::chrono::nanoseconds window_stall{0};
};

struct UploadOptions {
  int window_chunks = kDefaultWindowChunks;  // Chunks sent ahead of their ACK; 1 = stop-and-wait.
  // When set, kept up to date during the upload, so that the caller has the counts of an
  // upload that fails (e.g. one the server refuses at its commit).
  UploadResult* partial = nullptr;
};

// Called after every ACK with the durable byte count.
using UploadProgressFn = std::function<void(uint64_t durable_bytes, uint64_t total_bytes)>;

// Runs the upload. An ERROR from the server becomes its Status (STALE_ROUND ->
// FAILED_PRECONDITION, REJECTED_UPDATE -> INVALID_ARGUMENT, BUSY/ERR_INTERNAL ->
// UNAVAILABLE, ...); an ACK that contradicts the upload (wrong round, out of order, going
// backwards, past the end) aborts the session with ERR_PROTOCOL.
// REQUIRES: begin describes `blob`; options.window_chunks >= 1.
StatusOr<UploadResult> SendUpload(Session& session, const UploadBegin& begin, std::string_view blob,
                                  const UploadProgressFn& progress = nullptr,
                                  const UploadOptions& options = {});

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_UPLOAD_H_
