// Upload: sends one round's update over an authenticated session, resumably:
// UPLOAD_BEGIN tells the server the manifest and returns the durable offset it already
// holds (0 for a new upload, the acknowledged prefix after a broken connection, the
// whole size for a duplicate); chunks follow from there, each acknowledged once it is on
// the server's disk. One chunk is in flight at a time, so a broken connection costs at
// most one chunk of re-sending.
//
// Errors: OUT_OF_RANGE when the server says the round is not open (STALE_ROUND),
// INVALID_ARGUMENT when it refuses the update (REJECTED_UPDATE), UNAVAILABLE /
// DEADLINE_EXCEEDED for network trouble (reconnect and call again: it resumes).
//
// Thread-safety: uses the session exclusively for its duration.
#ifndef FEDEC_ROBOT_UPLOADER_H_
#define FEDEC_ROBOT_UPLOADER_H_

#include <cstdint>
#include <functional>
#include <string>

#include "proto_bin/session.h"
#include "robot/robot_state.h"

namespace fedec::robot {

struct UploadReport {
  int64_t resumed_from = 0;  // The server's durable offset at UPLOAD_BEGIN.
  int64_t bytes_sent = 0;    // Blob bytes sent in this call.
  double seconds = 0;
};

// `on_chunk(durable_bytes)` is called after each acknowledged chunk (progress, watchdog).
StatusOr<UploadReport> Upload(proto::ClientSession& session, const std::string& robot_id,
                              const PendingUpload& upload, uint32_t chunk_bytes,
                              const std::function<void(int64_t)>& on_chunk = nullptr);

// Turns an ERROR frame from the server into the status Upload documents.
Status ServerErrorToStatus(const proto::Error& error);

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_UPLOADER_H_
