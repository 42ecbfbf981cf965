// The validation-loss cost of each update codec, read from a `fedec experiment` JSON
// (its codec sweep, report.h `codecs`): cost % = 100 x (final average validation loss of
// Fed-EC with the codec / that with fp32 - 1). `fedec bench upload --val-loss-from` uses
// it so that the benchmark's headline (the smallest codec within 2 %) needs no figures
// copied by hand.
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_CODEC_COSTS_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_CODEC_COSTS_H_

#include <map>
#include <string>

#include "common/base/statusor.h"
#include "nlohmann/json.hpp"

namespace fedec::bench_upload {

struct CodecCosts {
  std::map<std::string, double> cost_pct;  // Codec spec (as swept) -> cost in %.
  std::string source;  // What the costs come from: model, rounds, E, budget, provenance.
};

// INVALID_ARGUMENT when the JSON has no codec sweep, no fp32 entry or a non-positive fp32
// loss; `path` names the file in the errors and the source.
StatusOr<CodecCosts> CodecCostsFromExperiment(const nlohmann::json& experiment,
                                              const std::string& path);

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_CODEC_COSTS_H_
