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

}  // namespace

int RunBenchTrain(int argc, char** argv) {
  std::string model_name = "wayfast-lite";
  std::string json_path;
  int batch = 16, iters = 20, warmup = 3, threads = 2;
  std::vector<std::string> names;
  for (const models::PresetInfo& p : models::AllPresets()) names.push_back(p.name);
  base::ConfigSchema schema(
      "fedec bench train",
      "Time training steps (zero grad + forward + loss + backward + Adam) of a model preset on "
      "one in-memory batch; prints the median step time. Same timed unit as "
      "peer/torch_models.py.",
      /*with_config_file=*/false);
  schema.Choice("model", &model_name, names, "model preset");
  schema.Int("batch", &batch, 1, 4096, "batch size");
  schema.Int("iters", &iters, 1, 100000, "timed steps");
  schema.Int("warmup", &warmup, 0, 1000, "untimed steps before timing");
  schema.Int("threads", &threads, 1, 256, "worker threads");
  schema.String("json", &json_path, "also write the results as one JSON object to this file");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;

  nn::SetNumThreads(threads);
  StatusOr<models::PresetInfo> info = models::FindPreset(model_name);
  StatusOr<std::unique_ptr<models::Model>> made = models::MakeModel(model_name, 0);
  if (!info.ok() || !made.ok()) {
    std::fprintf(stderr, "fedec bench train: %s\n", made.status().ToString().c_str());
    return 2;
  }
  models::Model& model = **made;
  model.SetTraining(true);
  const models::Batch b = MakeSyntheticBatch(*info, batch, 0);
  nn::Adam adam(model.parameters(), {.lr = 1e-4f, .weight_decay = 1e-5f});
  nn::Tensor grad;
  std::vector<double> times_ms;
  std::vector<float> losses;
  float loss = 0.0f;
  int64_t step_flops = 0;
  for (int i = 0; i < warmup + iters; ++i) {
    nn::ResetFlopCounter();
    const auto t0 = std::chrono::steady_clock::now();
    model.ZeroGrad();
    const nn::Tensor& out = model.Forward(b);
    loss = model.Loss(b, out, &grad);
    model.Backward(grad);
    adam.Step();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    step_flops = nn::FlopsCounted();
    losses.push_back(loss);
    if (i >= warmup) times_ms.push_back(ms);
    std::fprintf(stderr, "\rstep %d/%d: %.1f ms, loss %.5f", i + 1, warmup + iters, ms, loss);
  }
  std::fprintf(stderr, "\n");
  std::vector<double> sorted = times_ms;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  nlohmann::json result = {{"model", model_name},
                           {"params", model.ParameterCount()},
                           {"batch", batch},
                           {"threads", threads},
                           {"iters", iters},
                           {"step_ms_median", median},
                           {"step_ms_min", sorted.front()},
                           {"samples_per_s", batch / (median / 1e3)},
                           {"last_loss", loss},
                           // Every step's loss, warm-up included: the same seed and batch
                           // give the same sequence on every CPU up to rounding
                           // (docs/arm64.md compares x86-64 and aarch64).
                           {"losses", losses},
                           // The matrix products of one step (nn/flop_counter.h).
                           {"step_gflop", static_cast<double>(step_flops) / 1e9},
                           {"simd", nn::EigenSimdInUse()},
                           {"gflop_per_s", static_cast<double>(step_flops) / 1e6 / median}};
  std::printf("%s\n", result.dump().c_str());
  if (!json_path.empty()) {
    Status s = base::WriteFileAtomically(json_path, result.dump(2) + "\n");
    if (!s.ok()) {
      std::fprintf(stderr, "fedec bench train: writing %s: %s\n", json_path.c_str(),
                   s.ToString().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace fedec::tools
