// `fedec bench dbscan --n N --dim D [--points FILE --labels FILE --truth FILE] --json OUT`:
// times fedec's DBSCAN (common/fl/dbscan.h) on N x D embeddings.
//
// Data: either generated like peer/dbscan_bench.py (5 blobs, centres ~ N(0, 1)^D, point i
// in blob i % 5 at centre + N(0, sigma^2)^D; same distribution, fedec's own generator), or
// the very points that script wrote (--points peer_out/data/dbscan_<N>x512.f32,
// row-major little-endian fp32), so that fedec and sklearn cluster the same data.
// --labels (dbscan_<N>_sklearn.i32) compares fedec's labels with sklearn's (ARI and
// exact identity); --truth (dbscan_<N>_truth.i32) scores both against the ground truth.
// --peer-json (the script's results file) adds sklearn's median for the same N
// (algorithm auto, default 2 threads) and the ratio sklearn / fedec.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/stats.h"
#include "common/fl/adjusted_rand_index.h"
#include "common/fl/dbscan.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "tools/fedec/commands.h"
#include "tools/fedec/json_command.h"

namespace fedec::tools {
namespace {

struct Flags {
  int64_t n = 10000;
  int dim = 512;
  double eps = 4.0;
  int min_pts = 5;
  double sigma = 0.1;
  int threads = 2;
  int repeats = 3;
  std::string points, labels, truth, peer_json, json;
};

template <typename T>
StatusOr<std::vector<T>> ReadArray(const std::string& path, int64_t expected) {
  ASSIGN_OR_RETURN(std::string bytes,
                   base::ReadFileCapped(path, static_cast<uint64_t>(expected) * sizeof(T)));
  if (bytes.size() != static_cast<size_t>(expected) * sizeof(T)) {
    return InvalidArgumentError(fmt::format("{} holds {} bytes, expected {} ({} x {} bytes)",
                                            path, bytes.size(), expected * sizeof(T),
                                            expected, sizeof(T)));
  }
  std::vector<T> out(static_cast<size_t>(expected));
  std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(out.data()));
  return out;
}

std::vector<float> FiveBlobs(const Flags& f, std::vector<int>* truth) {
  std::mt19937_64 rng(0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> centres(static_cast<size_t>(5 * f.dim));
  for (double& c : centres) c = normal(rng);
  std::vector<float> x(static_cast<size_t>(f.n * f.dim));
  truth->resize(static_cast<size_t>(f.n));
  for (int64_t i = 0; i < f.n; ++i) {
    (*truth)[i] = static_cast<int>(i % 5);
    for (int d = 0; d < f.dim; ++d) {
      x[i * f.dim + d] = static_cast<float>(centres[(i % 5) * f.dim + d] + f.sigma * normal(rng));
    }
  }
  return x;
}

base::ConfigSchema MakeSchema(Flags* f) {
  base::ConfigSchema schema("fedec bench dbscan",
                            "Time DBSCAN on N x D embeddings (5 blobs, or the peer's files).",
                            /*with_config_file=*/false);
  schema.Int("n", &f->n, 1, 1'000'000, "number of points");
  schema.Int("dim", &f->dim, 1, 4096, "embedding dimension");
  schema.Double("eps", &f->eps, 1e-12, 1e12, "DBSCAN eps (dbscan_bench.py default 4.0)");
  schema.Int("min_pts", &f->min_pts, 1, 1'000'000, "DBSCAN minPts, the point included");
  schema.Double("sigma", &f->sigma, 0, 1e6, "blob standard deviation of generated data");
  schema.Int("threads", &f->threads, 1, 256, "worker threads");
  schema.Int("repeats", &f->repeats, 1, 1000, "timed runs (the median is reported)");
  schema.String("points", &f->points, "read N x D fp32 points from this file");
  schema.String("labels", &f->labels, "sklearn's int32 labels of the same points");
  schema.String("truth", &f->truth, "ground-truth int32 cluster ids of the points");
  schema.String("peer_json", &f->peer_json,
                "dbscan_bench.py's results JSON: report sklearn's median and the ratio");
  schema.String("json", &f->json, "write the results as JSON to this file");
  return schema;
}

// Adds sklearn's median for the same N from dbscan_bench.py's JSON, and the ratio.
Status AddPeer(const Flags& f, nlohmann::json* out) {
  ASSIGN_OR_RETURN(std::string text, base::ReadFileCapped(f.peer_json, 16 << 20));
  const nlohmann::json peer = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (peer.is_discarded() || !peer.contains("runs")) {
    return InvalidArgumentError(fmt::format("{}: not dbscan_bench.py's JSON", f.peer_json));
  }
  for (const nlohmann::json& run : peer["runs"]) {
    if (run.value("N", int64_t{-1}) == f.n && run.value("algorithm", "") == "auto" &&
        run.value("threads", nlohmann::json()) == "default(2)") {
      const double sk = run.value("median_s", 0.0);
      (*out)["sklearn_seconds_median"] = sk;
      (*out)["sklearn_over_fedec"] = sk / (*out)["seconds_median"].get<double>();
      return OkStatus();
    }
  }
  return NotFoundError(fmt::format("{} has no auto/2-thread run for N = {}", f.peer_json, f.n));
}

StatusOr<nlohmann::json> Run(const Flags& f) {
  std::vector<int> truth;
  std::vector<float> x;
  if (f.points.empty()) {
    x = FiveBlobs(f, &truth);
  } else {
    ASSIGN_OR_RETURN(x, ReadArray<float>(f.points, f.n * f.dim));
  }
  if (!f.truth.empty()) {
    ASSIGN_OR_RETURN(std::vector<int32_t> t, ReadArray<int32_t>(f.truth, f.n));
    truth.assign(t.begin(), t.end());
  }
  const fl::PointMatrix points{x.data(), f.n, f.dim};
  std::vector<double> seconds;
  fl::DbscanResult result;
  for (int r = 0; r < f.repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    ASSIGN_OR_RETURN(result, fl::Dbscan(points, {f.eps, f.min_pts, f.threads, 512}));
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::fprintf(stderr, "run %d/%d: %.4f s, %d clusters\n", r + 1, f.repeats, seconds.back(),
                 result.num_clusters);
  }
  nlohmann::json out = {
      {"n", f.n}, {"dim", f.dim}, {"eps", f.eps}, {"min_pts", f.min_pts},
      {"threads", f.threads}, {"repeats", f.repeats},
      {"data", f.points.empty() ? "generated 5 blobs" : f.points},
      {"seconds_median", base::Median(seconds)}, {"seconds_min", base::Quantile(seconds, 0)},
      {"seconds", seconds}, {"clusters", result.num_clusters},
      {"noise", result.noise_points}};
  if (!truth.empty()) {
    ASSIGN_OR_RETURN(out["ari_vs_truth"], fl::AdjustedRandIndex(truth, result.labels));
  }
  if (!f.labels.empty()) {
    ASSIGN_OR_RETURN(std::vector<int32_t> sk, ReadArray<int32_t>(f.labels, f.n));
    std::vector<int> sklearn(sk.begin(), sk.end());
    ASSIGN_OR_RETURN(out["ari_vs_sklearn"], fl::AdjustedRandIndex(sklearn, result.labels));
    out["labels_identical_to_sklearn"] = sklearn == result.labels;
  }
  if (!f.peer_json.empty()) RETURN_IF_ERROR(AddPeer(f, &out));
  return out;
}

}  // namespace

int RunBenchDbscan(int argc, char** argv) {
  Flags f;
  base::ConfigSchema schema = MakeSchema(&f);
  return RunJsonCommand("fedec bench dbscan", schema, argc, argv, &f.json, [&f] { return Run(f); });
}

}  // namespace fedec::tools
