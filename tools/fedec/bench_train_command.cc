// `fedec bench train --model PRESET --batch B --iters N --threads T [--json PATH]`: the
// median time of one training step (zero grad, forward, loss, backward, Adam step) of a
// model preset on one in-memory batch, the timed unit of peer/torch_models.py.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/stats.h"
#include "common/models/presets.h"
#include "common/nn/flop_counter.h"
#include "common/nn/optimizer.h"
#include "common/nn/parallel.h"
#include "common/nn/random.h"
#include "common/nn/simd_info.h"
#include "nlohmann/json.hpp"
#include "tools/fedec/commands.h"
#include "tools/fedec/synthetic_batch.h"

namespace fedec::tools {
namespace {

struct TrainFlags {
  std::string model = "wayfast-lite";
  std::string json_path;
  int batch = 16, iters = 20, warmup = 3, threads = 2;
};

StatusOr<TrainFlags> ParseTrainFlags(int argc, char** argv, bool* exit, int* exit_code) {
  TrainFlags f;
  std::vector<std::string> names;
  for (const models::PresetInfo& p : models::AllPresets()) names.push_back(p.name);
  base::ConfigSchema schema(
      "fedec bench train",
      "Time training steps (zero grad + forward + loss + backward + Adam) of a model preset on "
      "one in-memory batch; prints the median step time. Same timed unit as "
      "peer/torch_models.py.",
      /*with_config_file=*/false);
  schema.Choice("model", &f.model, names, "model preset");
  schema.Int("batch", &f.batch, 1, 4096, "batch size");
  schema.Int("iters", &f.iters, 1, 100000, "timed steps");
  schema.Int("warmup", &f.warmup, 0, 1000, "untimed steps before timing");
  schema.Int("threads", &f.threads, 1, 256, "worker threads");
  schema.String("json", &f.json_path, "also write the results as one JSON object to this file");
  ASSIGN_OR_RETURN(base::CommandLine cl, schema.Parse(argc, argv));
  *exit = cl.exit;
  *exit_code = cl.exit_code;
  return f;
}

struct TrainResult {
  int64_t params = 0;
  std::vector<double> step_ms;  // The timed steps, after the warmup.
  std::vector<float> losses;    // Every step's, warm-up included.
  float last_loss = 0;
  int64_t step_flops = 0;       // The matrix products of one step (nn/flop_counter.h).
};

StatusOr<TrainResult> RunTrainSteps(const TrainFlags& f) {
  nn::SetNumThreads(f.threads);
  ASSIGN_OR_RETURN(models::PresetInfo info, models::FindPreset(f.model));
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model, models::MakeModel(f.model, 0));
  model->SetTraining(true);
  const models::Batch b = MakeSyntheticBatch(info, f.batch, 0);
  nn::Adam adam(model->parameters(), {.lr = 1e-4f, .weight_decay = 1e-5f});
  nn::Tensor grad;
  TrainResult r;
  r.params = model->ParameterCount();
  for (int i = 0; i < f.warmup + f.iters; ++i) {
    nn::ResetFlopCounter();
    const auto t0 = std::chrono::steady_clock::now();
    model->ZeroGrad();
    const nn::Tensor& out = model->Forward(b);
    r.last_loss = model->Loss(b, out, &grad);
    model->Backward(grad);
    adam.Step();
    const double ms = 1e3 * base::SecondsSince(t0);
    r.step_flops = nn::FlopsCounted();
    r.losses.push_back(r.last_loss);
    if (i >= f.warmup) r.step_ms.push_back(ms);
    std::fprintf(stderr, "\rstep %d/%d: %.1f ms, loss %.5f", i + 1, f.warmup + f.iters, ms,
                 r.last_loss);
  }
  std::fprintf(stderr, "\n");
  return r;
}

nlohmann::json TrainJson(const TrainFlags& f, const TrainResult& r) {
  const double median = base::Median(r.step_ms);
  return {{"model", f.model},
          {"params", r.params},
          {"batch", f.batch},
          {"threads", f.threads},
          {"iters", f.iters},
          {"step_ms_median", median},
          {"step_ms_min", base::Quantile(r.step_ms, 0)},
          {"samples_per_s", f.batch / (median / 1e3)},
          {"last_loss", r.last_loss},
          // The same seed and batch give the same sequence on every CPU up to rounding
          // (docs/arm64.md compares x86-64 and aarch64).
          {"losses", r.losses},
          {"step_gflop", static_cast<double>(r.step_flops) / 1e9},
          {"simd", nn::EigenSimdInUse()},
          {"gflop_per_s", static_cast<double>(r.step_flops) / 1e6 / median}};
}

}  // namespace

int RunBenchTrain(int argc, char** argv) {
  bool exit = false;
  int exit_code = 0;
  StatusOr<TrainFlags> f = ParseTrainFlags(argc, argv, &exit, &exit_code);
  if (!f.ok()) return std::fprintf(stderr, "%s\n", f.status().ToString().c_str()), 2;
  if (exit) return exit_code;
  StatusOr<TrainResult> r = RunTrainSteps(*f);
  if (!r.ok()) {
    std::fprintf(stderr, "fedec bench train: %s\n", r.status().ToString().c_str());
    return 2;
  }
  const nlohmann::json result = TrainJson(*f, *r);
  std::printf("%s\n", result.dump().c_str());
  if (!f->json_path.empty()) {
    Status s = base::WriteFileAtomically(f->json_path, result.dump(2) + "\n");
    if (!s.ok()) {
      std::fprintf(stderr, "fedec bench train: writing %s: %s\n", f->json_path.c_str(),
                   s.ToString().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace fedec::tools
