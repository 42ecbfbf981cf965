// SummarizeSeeds: Table I over several experiment runs (one per fleet seed and
// initial-model seed): each mode's average validation loss and IPR as mean +- sample
// standard deviation over the runs, the per-round average loss as mean and band, bytes up
// and down per robot per round, the eps rules' ARI and noise robots per run, and the
// paper's claims checked across the runs.
//
// A claim "a < b" (or "a <= b") holds *beyond one standard deviation* when the one-std
// intervals do not touch: mean_a + std_a < mean_b - std_b; it holds *on the mean* when only
// mean_a < mean_b; it holds *in k of n runs* counted per run (the same fleet for both).
//
// Inputs are experiment.json objects (report.h); modes missing from a run are skipped for
// that run. Thread-safety: pure functions but for the files WriteSeedSummary writes.
#ifndef FEDEC_TOOLS_EXPERIMENT_SEED_SUMMARY_H_
#define FEDEC_TOOLS_EXPERIMENT_SEED_SUMMARY_H_

#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "nlohmann/json.hpp"

namespace fedec::experiment {

struct MeanStd {
  double mean = 0;
  double std = 0;  // Sample standard deviation (n - 1); 0 for one value.
  int n = 0;
};
MeanStd MeanAndStd(const std::vector<double>& values);

struct ModeSummary {
  std::string mode;
  std::vector<double> loss;  // Per run.
  MeanStd avg_val_loss;
  MeanStd ipr;  // FL modes only (n = 0 otherwise).
  std::vector<MeanStd> by_round;  // Per round over the runs.
  double upload_bytes_per_robot_per_round = 0;    // Mean over runs (FL modes).
  double download_bytes_per_robot_per_round = 0;
};

struct ClaimCheck {
  std::string claim;  // e.g. "Fed-EC < Local"
  bool on_mean = false;
  bool beyond_one_std = false;
  int runs_holding = 0;
  int runs = 0;
};

struct SeedSummary {
  std::vector<std::string> runs;  // Labels: "fleet seed F, init seed I".
  std::vector<ModeSummary> modes;
  MeanStd untrained_loss;
  MeanStd ari;
  std::vector<ClaimCheck> claims;
};

// INVALID_ARGUMENT when no run is given or a run lacks the four modes of Table I.
StatusOr<SeedSummary> SummarizeSeeds(const std::vector<nlohmann::json>& runs);

nlohmann::json SeedSummaryToJson(const SeedSummary& summary);
std::string SeedSummaryMarkdown(const SeedSummary& summary, const std::vector<nlohmann::json>& runs);

// Writes summary.json, summary.md and loss_band.png into out_dir.
Status WriteSeedSummary(const SeedSummary& summary, const std::vector<nlohmann::json>& runs,
                        const std::string& out_dir);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_SEED_SUMMARY_H_
