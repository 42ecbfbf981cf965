// RELIABILITY.md D6: poisoned updates refused by the live server with REJECTED_UPDATE,
// never counted (also after a restart), and the robust aggregation rules measured on a
// clean and a poisoned cluster.
#include <cmath>
#include <limits>
#include <random>

#include "common/base/check.h"
#include "common/fl/robust_aggregation.h"
#include "common/fl/weighted_average.h"
#include "proto_bin/blob_format.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using tensor::ModelState;

double L2(const ModelState& m) {
  double sum = 0;
  for (const auto& t : m.tensors) {
    for (float v : t.values) sum += static_cast<double>(v) * v;
  }
  return std::sqrt(sum);
}

// A full blob with a chosen byte of its body patched and the body hash redone: the blob
// decoder then judges the content (an unknown codec = a wrong dtype), not the hash.
std::string WithCodecByte(const ModelState& m, uint8_t codec) {
  proto::BlobEncodeOptions options;
  options.zlib_level = 0;
  options.shuffle = false;
  std::string blob = proto::EncodeBlob(m, proto::BlobKind::kFull, 0, options);
  const size_t name_len = m.tensors[0].name.size();
  blob[64 + 4 + 2 + name_len + 1] = static_cast<char>(codec);  // count, str16 name, flags
  auto sha = proto::Sha256Of(std::string_view(blob).substr(64));
  blob.replace(32, 32, reinterpret_cast<const char*>(sha.data()), 32);
  return blob;
}

struct RuleResult {
  std::string rule;
  double clean_pct = 0;     // Distance to the clean mean, % of the honest update norm, clean run.
  double poisoned_pct = 0;  // The same with the poisoned robots in.
};

// The cluster of n honest robots (base + a small step each) plus poisoned ones.
std::vector<RuleResult> RobustRules(int honest, int poisoned, uint64_t seed) {
  const ModelState base = ValidModel(1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  ModelState direction = base;
  for (auto& t : direction.tensors) for (float& v : t.values) v += noise(rng);
  std::vector<ModelState> clean;
  for (int i = 0; i < honest; ++i) {
    ModelState m = ModelLerp(base, direction, 1.0f);
    for (auto& t : m.tensors) for (float& v : t.values) v += 0.5f * noise(rng);
    clean.push_back(std::move(m));
  }
  std::vector<ModelState> attacked = clean;
  for (int i = 0; i < poisoned; ++i) {
    // Alternate: a x1000 step and a sign-flipped x10 step (both finite: validation passes
    // them when no norm bound is set, which is what the rules must then absorb).
    attacked[static_cast<size_t>(i)] = ModelLerp(base, clean[static_cast<size_t>(i)], i % 2 == 0 ? 1000.0f : -10.0f);
  }
  auto mean = [&](const std::vector<ModelState>& ms, double clip) {
    fl::WeightedAverager avg(base, clip);
    for (const auto& m : ms) CHECK(avg.Add(m, 100).ok());
    return *avg.Result();
  };
  auto ptrs = [](const std::vector<ModelState>& ms) {
    std::vector<const ModelState*> p;
    for (const auto& m : ms) p.push_back(&m);
    return p;
  };
  const ModelState truth = mean(clean, 0);
  const double step = ModelDistance(base, truth);
  const double clip = 1.5 * ModelDistance(base, clean[0]);
  std::vector<RuleResult> results;
  auto add = [&](const std::string& rule, const ModelState& c, const ModelState& p) {
    results.push_back({rule, 100 * ModelDistance(c, truth) / step, 100 * ModelDistance(p, truth) / step});
  };
  add("mean", truth, mean(attacked, 0));
  add(fmt::format("mean, delta clipped to {:.2f}", clip), mean(clean, clip), mean(attacked, clip));
  auto cp = ptrs(clean), ap = ptrs(attacked);
  add("trimmed mean 0.2", *fl::CoordinateWiseTrimmedMean(cp, 0.2), *fl::CoordinateWiseTrimmedMean(ap, 0.2));
  add("coordinate median", *fl::CoordinateWiseMedian(cp), *fl::CoordinateWiseMedian(ap));
  return results;
}

}  // namespace

void RunPoisoningSuite(const RunOptions& options, Report& report) {
  const ModelState good = ValidModel(9);
  const double norm = L2(good);
  ServerSetup setup;
  setup.robots = 12;
  setup.extra_args = {"--max-model-l2-norm", fmt::format("{}", 10 * norm)};
  auto server = LiveServer::Create("poison", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "D6: start")) return;
  LiveServer& s = **server;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    std::string name;
    std::string blob;
    uint64_t num_samples = 100;
  };
  std::vector<Case> cases;
  auto mutated = [&](auto change) {
    ModelState m = good;
    change(m);
    return proto::EncodeBlob(m, proto::BlobKind::kFull, 0);
  };
  cases.push_back({"one NaN", mutated([&](ModelState& m) { m.tensors[2].values[7] = nan; })});
  cases.push_back({"one Inf", mutated([&](ModelState& m) {
                     m.tensors[0].values[0] = std::numeric_limits<float>::infinity(); })});
  cases.push_back({"one layer missing", mutated([](ModelState& m) { m.tensors.pop_back(); })});
  cases.push_back({"wrong shape", mutated([](ModelState& m) {
                     auto& t = m.tensors[0];
                     t.shape = {static_cast<int64_t>(t.values.size())}; })});
  cases.push_back({"wrong dtype (codec 9)", WithCodecByte(good, 9)});
  cases.push_back({"norm x1000", mutated([](ModelState& m) {
                     for (auto& t : m.tensors) for (float& v : t.values) v *= 1000; })});
  cases.push_back({"num_samples 1e9", proto::EncodeBlob(good, proto::BlobKind::kFull, 0), 1'000'000'000});
  int rejected = 0, robot = 1;
  for (const Case& c : cases) {
    StatusOr<proto::Message> reply = UploadWhole(s, robot++, c.blob, c.num_samples);
    const auto* e = reply.ok() ? std::get_if<proto::Error>(&*reply) : nullptr;
    const bool ok = e != nullptr && e->code == proto::ErrorCode::kRejectedUpdate;
    rejected += ok;
    report.Check(ok, "D6: " + c.name + " is refused with REJECTED_UPDATE: " +
                         (e ? e->text : reply.ok() ? "accepted" : reply.status().ToString()));
  }
  // A sign flip of a full model keeps its norm: validation cannot tell; measured below.
  StatusOr<proto::Message> flipped = UploadWhole(s, robot++, mutated([](ModelState& m) {
    for (auto& t : m.tensors) for (float& v : t.values) v = -v; }), 100);
  const bool flip_accepted = flipped.ok() && std::holds_alternative<proto::ChunkAck>(*flipped);
  StatusOr<proto::Message> honest = UploadWhole(s, robot++, proto::EncodeBlob(good, proto::BlobKind::kFull, 0), 100);
  report.Check(honest.ok() && std::holds_alternative<proto::ChunkAck>(*honest), "D6: an honest upload is accepted");
  const int counted_expected = 1 + flip_accepted;
  StatusOr<nlohmann::json> st = s.StatusJson();
  report.Check(st.ok() && (*st)["uploads_in_round"] == counted_expected,
               fmt::format("D6: only the {} accepted uploads are counted", counted_expected));
  s.Kill();
  report.Check(s.Start().ok(), "D6: restart");
  st = s.StatusJson();
  report.Check(st.ok() && (*st)["uploads_in_round"] == counted_expected,
               fmt::format("D6: after a restart still only {} uploads are counted (got {})",
                           counted_expected, st.ok() ? (*st)["uploads_in_round"].dump() : "?"));
  std::string rules;
  const int honest_n = 8, poisoned_n = 2;
  for (const RuleResult& r : RobustRules(honest_n, poisoned_n, options.seed)) {
    rules += fmt::format("{}: clean {:.1f} %, poisoned {:.1f} %; ", r.rule, r.clean_pct, r.poisoned_pct);
  }
  report.Figure("Poisoning",
                fmt::format("{}/{} invalid updates (NaN, Inf, layer missing, shape, dtype, norm "
                            "x1000, num_samples 1e9) refused with REJECTED_UPDATE by the live "
                            "server and not counted; a sign-flipped full model is {} (same "
                            "norm). Robust rules, {} honest + {} poisoned (x1000 step, -10x "
                            "step) per cluster, distance to the clean mean as % of the honest "
                            "step: {}",
                            rejected, cases.size(), flip_accepted ? "accepted" : "refused",
                            honest_n, poisoned_n, rules));
  MeasureServerAggregationRules(options, report);
}

}  // namespace fedec::reliability
