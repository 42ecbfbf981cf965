// `fedec bench aggregate --model-mb M --robots R --json OUT`: the streaming weighted
// average (common/fl/weighted_average.h) on R synthetic fp32 models of M MB each, timed
// on one thread, reported as GB/s of fp32 input per core (the server's aggregation cost:
// a 76.5 MB wayfast model per robot, a thousand robots).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/stats.h"
#include "common/fl/weighted_average.h"
#include "nlohmann/json.hpp"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

struct Flags {
  double model_mb = 76.5;
  int robots = 8;
  int repeats = 3;
  std::string json;
};

// R distinct models of the same layout (a few tensors, like a network's layers).
std::vector<tensor::ModelState> MakeModels(const Flags& f) {
  const int64_t values = static_cast<int64_t>(f.model_mb * 1e6 / 4);
  const int64_t per_tensor = std::max<int64_t>(values / 16, 1);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<tensor::ModelState> models(static_cast<size_t>(f.robots));
  for (int r = 0; r < f.robots; ++r) {
    for (int t = 0; t < 16; ++t) {
      std::vector<float> v(static_cast<size_t>(per_tensor));
      for (float& x : v) x = u(rng);
      models[r].tensors.push_back({"layer" + std::to_string(t), {per_tensor}, std::move(v)});
    }
  }
  return models;
}

}  // namespace

int RunBenchAggregate(int argc, char** argv) {
  Flags f;
  base::ConfigSchema schema("fedec bench aggregate",
                            "Time the streaming weighted average of R fp32 models.",
                            /*with_config_file=*/false);
  schema.Double("model_mb", &f.model_mb, 0.001, 4096, "size of one fp32 model in MB");
  schema.Int("robots", &f.robots, 1, 10000, "models averaged per run");
  schema.Int("repeats", &f.repeats, 1, 1000, "timed runs (the median is reported)");
  schema.String("json", &f.json, "write the results as JSON to this file");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  std::fprintf(stderr, "generating %d models of %.1f MB\n", f.robots, f.model_mb);
  const std::vector<tensor::ModelState> models = MakeModels(f);
  const double input_bytes = 4.0 * static_cast<double>(models[0].TotalElements()) * f.robots;
  std::vector<double> seconds;
  for (int rep = 0; rep < f.repeats; ++rep) {
    const auto start = std::chrono::steady_clock::now();
    fl::WeightedAverager averager(models[0]);
    for (int r = 0; r < f.robots; ++r) CHECK_OK(averager.Add(models[r], 450.0 + r));
    StatusOr<tensor::ModelState> mean = averager.Result();
    CHECK_OK(mean.status());
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::fprintf(stderr, "run %d/%d: %.3f s\n", rep + 1, f.repeats, seconds.back());
  }
  const double median = base::Median(seconds);
  nlohmann::json out = {{"model_mb", f.model_mb},
                        {"robots", f.robots},
                        {"threads", 1},
                        {"input_bytes", input_bytes},
                        {"seconds_median", median},
                        {"seconds", seconds},
                        {"gb_per_s_per_core", input_bytes / median / 1e9}};
  std::printf("%s\n", out.dump(2).c_str());
  if (!f.json.empty()) {
    if (Status s = base::WriteFileAtomically(f.json, out.dump(2) + "\n"); !s.ok()) {
      std::fprintf(stderr, "fedec bench aggregate: %s\n", s.ToString().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace fedec::tools
