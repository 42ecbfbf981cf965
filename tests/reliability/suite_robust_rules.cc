// RELIABILITY.md D6, robust aggregation as the server runs it: one live round per rule
// (`--aggregation mean | median | trimmed_mean`) with every robot in one cluster, first
// clean (n honest robots, each the same small step from a base plus its own noise), then
// poisoned (the same with one robot's step x1000 and one's sign-flipped x10, finite and
// within the norm bound the test sets, so only the rule stands between them and the
// model). The figure is the distance of the cluster model the server sends back to the
// honest robots' mean, in % of the honest step.
#include <cmath>
#include <random>

#include "common/fl/weighted_average.h"
#include "proto_bin/blob_format.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using tensor::ModelState;

struct Fleet {
  ModelState base;
  std::vector<ModelState> clean;
  std::vector<ModelState> attacked;
  ModelState honest_mean;
};

Fleet MakeFleet(int robots, uint64_t seed) {
  Fleet f;
  f.base = ValidModel(1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  ModelState direction = f.base;
  for (auto& t : direction.tensors) for (float& v : t.values) v += noise(rng);
  for (int i = 0; i < robots; ++i) {
    ModelState m = direction;
    for (auto& t : m.tensors) for (float& v : t.values) v += 0.5f * noise(rng);
    f.clean.push_back(std::move(m));
  }
  f.attacked = f.clean;
  f.attacked[0] = ModelLerp(f.base, f.clean[0], 1000.0f);
  f.attacked[1] = ModelLerp(f.base, f.clean[1], -10.0f);
  fl::WeightedAverager mean(f.base);
  for (const ModelState& m : f.clean) CHECK(mean.Add(m, 100).ok());
  f.honest_mean = *mean.Result();
  return f;
}

// One round of `models` on a fresh server with `rule`; the cluster model robot 1 gets.
StatusOr<ModelState> LiveRound(const std::string& rule, const std::vector<ModelState>& models) {
  ServerSetup setup;
  setup.robots = static_cast<int>(models.size()) + 1;
  setup.expected_robots = static_cast<int>(models.size());
  setup.extra_args = {"--aggregation", rule, "--trim-fraction", "0.2", "--eps", "1000",
                      "--max-model-l2-norm", "0"};
  ASSIGN_OR_RETURN(std::unique_ptr<LiveServer> s, LiveServer::Create("rule", setup));
  RETURN_IF_ERROR(s->Start());
  proto::BlobEncodeOptions raw;  // Noise does not compress: spare the CPU.
  raw.zlib_level = 0;
  raw.shuffle = false;
  for (size_t i = 0; i < models.size(); ++i) {
    const int robot = static_cast<int>(i) + 1;
    ASSIGN_OR_RETURN(proto::Message reply,
                     UploadWhole(*s, robot,
                                 proto::EncodeBlob(models[i], proto::BlobKind::kFull, 0, raw),
                                 100));
    if (!std::holds_alternative<proto::ChunkAck>(reply)) {
      return InternalError(fmt::format("robot {}'s upload was not committed", robot));
    }
  }
  ASSIGN_OR_RETURN(proto::ClientSession c, s->Connect(1));
  RETURN_IF_ERROR(c.Send(proto::ModelRequest{0}));
  for (int replies = 0; replies < 100; ++replies) {
    ASSIGN_OR_RETURN(proto::Message m, c.Receive());
    if (auto* model = std::get_if<proto::ModelMsg>(&m)) {
          if (model->blob.empty()) return InternalError("robot 1 got no cluster model (noise)");
      ASSIGN_OR_RETURN(proto::Blob blob, proto::DecodeBlob(model->blob));
      return std::move(blob.state);
    }
    if (std::holds_alternative<proto::Error>(m)) return InternalError("MODEL_REQUEST refused");
  }
  return DeadlineExceededError("no cluster model after 100 replies");
}

}  // namespace

void MeasureServerAggregationRules(const RunOptions& options, Report& report) {
  const int robots = 8;
  const Fleet fleet = MakeFleet(robots, options.seed + 40);
  const double step = ModelDistance(fleet.base, fleet.honest_mean);
  std::string text;
  double poisoned_mean_pct = 0;
  for (const char* rule : {"mean", "median", "trimmed_mean"}) {
    StatusOr<ModelState> clean = LiveRound(rule, fleet.clean);
    StatusOr<ModelState> poisoned = LiveRound(rule, fleet.attacked);
    if (!report.Check(clean.ok() && poisoned.ok(),
                      fmt::format("D6: live {} rounds: {}", rule,
                                  (clean.ok() ? poisoned.status() : clean.status()).ToString()))) {
      continue;
    }
    const double clean_pct = 100 * ModelDistance(*clean, fleet.honest_mean) / step;
    const double poisoned_pct = 100 * ModelDistance(*poisoned, fleet.honest_mean) / step;
    if (std::string(rule) == "mean") {
      poisoned_mean_pct = poisoned_pct;
      report.Check(clean_pct < 0.1, fmt::format("D6: the server's clean mean is the honest mean "
                                                "({:.3f} % of the step)", clean_pct));
    } else {
      // One x1000 and one -10x robot of 8 are within both rules' tolerance: their steps
      // point opposite ways, so per coordinate trimming 1 at each end cuts both.
      report.Check(poisoned_pct < 100, fmt::format("D6: {} keeps the poisoned model within one "
                                                   "honest step of the honest mean ({:.1f} %)",
                                                   rule, poisoned_pct));
    }
    text += fmt::format("{}{}: clean {:.1f} %, poisoned {:.1f} %", text.empty() ? "" : "; ",
                        rule, clean_pct, poisoned_pct);
  }
  report.Check(poisoned_mean_pct > 1000, "D6: the poisoned mean is far off (the attack works)");
  report.Figure("Poisoning",
                fmt::format("live server, `--aggregation` per round, {} robots in one cluster "
                            "(trim_fraction 0.2), 2 poisoned (x1000 step, -10x step), distance "
                            "of the cluster model sent to the honest mean in % of the honest "
                            "step: {}",
                            robots, text));
}

}  // namespace fedec::reliability
