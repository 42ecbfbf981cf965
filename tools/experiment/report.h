// The experiment's outputs in --out: experiment.json (the fields of DESIGN.md §3 and
// more; the same object goes to --json PATH), report.md (every table, the figures of
// figures.h, the epoch budget, the models' layout, run times), and the figures.
//
// JSON fields (units in names):
//   budget (paper | custom), fleet_seed (fleet.json's; null if absent), init_seed, eps,
//   embedder, untrained_avg_val_loss (the initial model), score_loss_weights (WayFAST's
//   w_bin every mode is scored with; [] for BADGR), model, params, data, transport, rounds, local_epochs, codec, seed, batch,
//   learning_rate, data_fraction, seconds, environments
//   epoch_budget   {local, central, fedavg, fedec}: epochs each model trained in all
//   modes.<local|central|fedavg|fedec|ifca|cfl>: {avg_val_loss, ipr (FL modes), local_epochs,
//       epochs_total, seconds, avg_val_loss_by_round, FL modes also
//       upload_bytes_per_robot_per_round, download_bytes_per_robot_per_round (0: tcp),
//       avg_val_loss_by_round_per_robot ([round][robot]),
//       per_robot: [{id, environment, val_loss, upload_bytes, download_bytes (FL),
//                    cluster (FL), beats_local (FL)}]}   (ifca, cfl: when --extra-modes)
//   clustering     {ari, clusters: [{cluster, robots, environments}], noise: [ids],
//                   eps_rules: [{rule (auto | gap | silhouette | hand), eps, ari, clusters, noise_robots}],
//                   pca: {explained_variance_ratio, robots: [{id, x, y}], joiners: [...]}}
//   transfer       [{id, environment, cluster, cluster_model_loss, fedavg_model_loss,
//                    local_only_loss, initial_model_loss}]
//   epochs_sweep   {target_loss, target_rule, rounds, points: [{local_epochs,
//                   rounds_to_target (null: not reached), avg_val_loss_by_round, seconds}]}
//   codecs         [{codec, final_avg_val_loss, first_round_bytes_per_robot,
//                    bytes_per_robot_per_round, upload_bytes_per_robot, avg_val_loss_by_round}]
//   upload_bytes   {robot: {local, central, fedavg, fedec}} (central: the raw dataset)
//   models         {mode: {robot or "central": path relative to --out}}
//
// Thread-safety: pure functions but for the files written.
#ifndef FEDEC_TOOLS_EXPERIMENT_REPORT_H_
#define FEDEC_TOOLS_EXPERIMENT_REPORT_H_

#include <string>
#include <vector>

#include "common/base/status.h"
#include "nlohmann/json.hpp"
#include "tools/experiment/experiment.h"

namespace fedec::experiment {

nlohmann::json ResultToJson(const ExperimentResult& result);
// result.eps_rules: [{rule, eps, ari, clusters, noise_robots}].
nlohmann::json EpsRulesJson(const ExperimentResult& result);
std::string ReportMarkdown(const ExperimentResult& result, const std::vector<std::string>& figures);
// Writes the figures, report.md and experiment.json into result.options.out_dir, and the
// JSON to `json_path` too when it is not empty.
Status WriteReport(const ExperimentResult& result, const std::string& json_path);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_REPORT_H_
