// SetupRound: the benchmark's round 1, which gives each robot the delta base its measured
// round-2 upload is taken against (the server accepts a delta only against the cluster
// model of the last round the robot took part in). Every robot uploads `initial` as a full
// fp32 model over an unthrottled session, the server clusters them and aggregates, and
// each robot asks for its round-1 model as the robot daemon does (MODEL_REQUEST). None of
// this is measured.
//
// Thread-safety: a function.
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_SETUP_ROUND_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_SETUP_ROUND_H_

#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "tools/bench_upload/bench_server.h"

namespace fedec::bench_upload {

// The cluster model every robot received for round 1. Errors: an upload or request that
// fails, a robot left as noise, robots given different models. REQUIRES: the server's
// open round is 1 and it expects exactly `robots` uploads.
StatusOr<tensor::ModelState> RunSetupRound(const BenchServer& server,
                                           const std::vector<std::string>& robots,
                                           const tensor::ModelState& initial,
                                           const std::vector<float>& embedding,
                                           uint64_t num_samples);

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_SETUP_ROUND_H_
