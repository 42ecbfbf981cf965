// Workload: the honest robot traffic the reliability suites run next to their attacks:
// valid weight blobs of the server's preset (badgr-lite), uploads through the real
// client path (proto::ClientSession + proto::SendUpload), and the goodput of such
// uploads, measured with and without an attack running.
//
// Thread-safety: functions are thread-safe; a GoodputMeter is used from one thread.
#ifndef FEDEC_TESTS_RELIABILITY_WORKLOAD_H_
#define FEDEC_TESTS_RELIABILITY_WORKLOAD_H_

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "proto_bin/upload.h"
#include "tests/support/live_server.h"

namespace fedec::reliability {

// The live fedec-server harness is the shared test-support library's.
using testing::LiveServer;
using testing::ServerSetup;

// The badgr-lite model the server's layout expects, initialised with `seed`.
tensor::ModelState ValidModel(uint64_t seed);
// Its full-model blob.
std::string ValidBlob(uint64_t seed);
// The 4-float embedding the suites use (the server runs with --embedding-dim 4).
std::vector<float> TestEmbedding(int robot);

// a + scale * (b - a), tensor by tensor (same layouts), and the L2 distance of a and b.
tensor::ModelState ModelLerp(const tensor::ModelState& a, const tensor::ModelState& b,
                             float scale);
double ModelDistance(const tensor::ModelState& a, const tensor::ModelState& b);

struct UploadOutcome {
  Status status;
  proto::UploadResult result;
  double seconds = 0;
};

// Uploads `blob` for `round` as robot `robot` through a fresh session. `last_ack`, when
// given, follows every durable_bytes the server acknowledged.
UploadOutcome UploadAs(const LiveServer& server, int robot, uint64_t round,
                       const std::string& blob, uint32_t chunk_bytes,
                       double rate_bits_per_s = 0, std::atomic<uint64_t>* last_ack = nullptr);

// The same through `via` (a FaultProxy) instead of the server's own address.
UploadOutcome UploadVia(const LiveServer& server, const base::HostPort& via, int robot,
                        uint64_t round, const std::string& blob, uint32_t chunk_bytes,
                        proto::SessionOptions options, std::atomic<uint64_t>* last_ack = nullptr);

// UPLOAD_BEGIN for `blob` as robot `robot` on a fresh session: the server's resume offset
// (total size when the upload is committed).
StatusOr<uint64_t> ResumeOffset(const LiveServer& server, int robot, uint64_t round,
                                const std::string& blob, uint32_t chunk_bytes);

// Uploads `blob` for round 1 as `robot` claiming `num_samples`, unthrottled, in default
// chunks, stopping at the first reply that is not a CHUNK_ACK; the last reply.
StatusOr<proto::Message> UploadWhole(const LiveServer& s, int robot, const std::string& blob,
                                     uint64_t num_samples);

// Goodput of complete uploads by robots first_robot, first_robot + 1, ... (each robot
// uploads once per round, so every measurement uses a fresh one).
class GoodputMeter {
 public:
  GoodputMeter(const LiveServer& server, int first_robot, std::string blob)
      : server_(server), next_robot_(first_robot), blob_(std::move(blob)) {}
  // Runs `uploads` uploads one after the other; returns their times in seconds, or the
  // first failure.
  StatusOr<std::vector<double>> Measure(int uploads, double rate_bits_per_s);
  int next_robot() const { return next_robot_; }

 private:
  const LiveServer& server_;
  int next_robot_;
  std::string blob_;
};

}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_WORKLOAD_H_
