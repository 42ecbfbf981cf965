#include "tools/bench_upload/codec_costs.h"

#include "fmt/format.h"

namespace fedec::bench_upload {

StatusOr<CodecCosts> CodecCostsFromExperiment(const nlohmann::json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("codecs") || !j["codecs"].is_array() || j["codecs"].empty()) {
    return InvalidArgumentError(fmt::format("{}: no codec sweep ('codecs')", path));
  }
  double fp32 = 0;
  for (const auto& c : j["codecs"]) {
    if (c.value("codec", "") == "fp32") fp32 = c.value("final_avg_val_loss", 0.0);
  }
  if (!(fp32 > 0)) {
    return InvalidArgumentError(
        fmt::format("{}: the codec sweep has no fp32 run with a positive loss", path));
  }
  CodecCosts out;
  for (const auto& c : j["codecs"]) {
    out.cost_pct[c.value("codec", "")] = 100 * (c.value("final_avg_val_loss", 0.0) / fp32 - 1);
  }
  std::string commit = "unknown commit";
  if (j.contains("provenance")) commit = "commit " + j["provenance"].value("commit", "?");
  out.source = fmt::format("fedec experiment {} ({}, {} rounds, E = {}, budget {}, {})", path,
                           j.value("model", "?"), j.value("rounds", 0), j.value("local_epochs", 0),
                           j.value("budget", "custom"), commit);
  return out;
}

}  // namespace fedec::bench_upload
