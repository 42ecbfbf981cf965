// LinkPipeline: the robot's uplink kept busy across a sequence of uploads. A worker thread
// prepares payload k+1 (serialises a bag, compresses a folder, encodes an update) while the
// calling thread sends payload k through proto::SendUpload over a ClientSession paced by
// the token bucket, so that preparing a payload costs link time only when it takes longer
// than the transfer before it. Each payload is one upload (UPLOAD_BEGIN needs its size and
// SHA-256, so a payload must be complete before its first byte), split into parts of at
// most part_bytes (the server's blob cap), each uploaded as its own robot.
//
// What is measured per transfer (TransferRecord): the CPU time the worker thread spent
// preparing it (CLOCK_THREAD_CPUTIME_ID), the time the link waited for it after the
// previous transfer ended, the window stalls, and the transfer itself. The wait for the
// very first payload is reported apart (startup_s).
//
// Thread-safety: Run is called from one thread; makers run on the worker, in order.
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_LINK_PIPELINE_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_LINK_PIPELINE_H_

#include <functional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "proto_bin/message.h"
#include "tools/bench_upload/bench_server.h"
#include "tools/bench_upload/upload_report.h"

namespace fedec::bench_upload {

struct Payload {
  TransferRecord record;  // what, model, codec, link; the rest is filled in by the pipeline.
  std::string bytes;
  const BenchServer* server = nullptr;
  std::vector<std::string> robots;  // One per part; REQUIRES: enough for the parts.
  uint64_t round = 1;
  uint64_t num_samples = 1;
  std::vector<float> embedding;
  // The server stores every byte, then refuses the upload when it commits it (raw data
  // is not a weight blob): REJECTED_UPDATE is then the expected end of each part.
  bool refused_at_commit = false;
  // One UPLOAD_BEGIN per part (sizes and SHA-256s), made by PlanParts.
  std::vector<proto::UploadBegin> begins;
};

using PayloadMaker = std::function<StatusOr<Payload>()>;

struct LinkOptions {
  double rate_mbps = 12;
  uint32_t chunk_bytes = 1024 * 1024;
  int window_chunks = 4;
  uint64_t part_bytes = 128ull << 20;
};

// Splits the payload into parts and computes their UPLOAD_BEGINs (the SHA-256 of each).
// Errors: fewer robots than parts.
Status PlanParts(Payload* payload, const LinkOptions& options);

// Uploads one payload (planning its parts first if needed); fills bytes, wire_bytes, parts,
// seconds, window stalls and the verdict. Fails when an upload ends otherwise than expected.
StatusOr<TransferRecord> UploadPayload(Payload& payload, const LinkOptions& options);

struct PipelineResult {
  std::vector<TransferRecord> transfers;
  double startup_s = 0;
};

// Runs every maker on a worker (at most one finished payload waiting), uploading each in
// order on this thread. `on_done` is called after each transfer.
StatusOr<PipelineResult> RunPipeline(const std::vector<PayloadMaker>& makers,
                                     const LinkOptions& options,
                                     const std::function<void(const TransferRecord&)>& on_done);

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_LINK_PIPELINE_H_
