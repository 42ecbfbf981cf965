// RunExperiment's fleet loading.
#include <array>
#include <chrono>
#include <numeric>

#include "common/embed/embedder.h"
#include "common/models/trainer.h"
#include "common/nn/losses.h"
#include "fmt/format.h"
#include "tools/experiment/experiment_internal.h"
#include "tools/experiment/fleet_manifest.h"

namespace fedec::experiment {

std::string WorkDir(const ExperimentOptions& options) {
  return options.work_dir.empty() ? options.out_dir + "/work" : options.work_dir;
}

std::function<void(const std::string&)> Prefixed(
    const std::function<void(const std::string&)>& progress, const std::string& what) {
  if (!progress) return nullptr;
  return [progress, what](const std::string& line) { progress("[" + what + "] " + line); };
}

// One weighting for every mode's score: the options' (--score-loss-weights), or WayFAST's
// w_bin over the union of the training robots' training splits (Central's training set),
// as the reference computes it over its training set (nn::WayfastBinWeightsFromCounts);
// nothing for BADGR.
Status SetScoreLossWeights(const ExperimentOptions& options, Fleet* fleet,
                           ExperimentResult* result) {
  if (fleet->preset.kind != models::ModelKind::kWayfast) return OkStatus();
  if (!options.score_loss_weights.empty()) {
    if (options.score_loss_weights.size() != nn::kWayfastBins) {
      return InvalidArgumentError(fmt::format("--score-loss-weights has {} values, not one per "
                                              "mu bin ({})",
                                              options.score_loss_weights.size(),
                                              nn::kWayfastBins));
    }
    result->score_loss_weights = options.score_loss_weights;
    for (auto& r : fleet->data) r->score_loss_weights = result->score_loss_weights;
    return OkStatus();
  }
  std::array<double, nn::kWayfastBins> total{};
  for (const RobotData* r : fleet->robots) {
    std::vector<size_t> rows(r->train_rows.size());
    std::iota(rows.begin(), rows.end(), size_t{0});
    ASSIGN_OR_RETURN(auto counts, models::WayfastPathBinCounts(fleet->preset, *r->train, rows));
    for (size_t b = 0; b < total.size(); ++b) total[b] += counts[b];
  }
  const nn::WayfastBinWeights w = nn::WayfastBinWeightsFromCounts(total);
  result->score_loss_weights.assign(w.begin(), w.end());
  for (auto& r : fleet->data) r->score_loss_weights = result->score_loss_weights;
  return OkStatus();
}

StatusOr<Fleet> LoadFleet(const ExperimentOptions& options, ExperimentResult* result) {
  const auto start = std::chrono::steady_clock::now();
  Fleet fleet;
  ASSIGN_OR_RETURN(fleet.preset, models::FindPreset(options.model));
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model, models::MakeModel(options.model));
  result->preset = options.model;
  result->parameters = model->ParameterCount();
  ASSIGN_OR_RETURN(FleetManifest manifest, ReadFleetManifest(options.data_dir));
  result->environments = manifest.environments;
  result->fleet_seed = manifest.seed;
  ASSIGN_OR_RETURN(std::unique_ptr<embed::Embedder> embedder,
                   embed::MakeEmbedder(options.embedder));
  fleet.embedding_dim = embedder->dim();
  RobotDataOptions data_options;
  data_options.data_fraction = options.data_fraction;
  for (const FleetMember& member : manifest.robots) {
    ASSIGN_OR_RETURN(RobotData r, LoadRobotData(manifest, member, *embedder, data_options));
    fleet.data.push_back(std::make_unique<RobotData>(std::move(r)));
    const RobotData* d = fleet.data.back().get();
    RobotInfo info{member.id,
                   member.environment,
                   d->environment,
                   static_cast<int64_t>(d->train_rows.size()),
                   static_cast<int64_t>(d->validation_rows.size()),
                   d->dataset_bytes,
                   d->embedding};
    (member.joins_later ? fleet.joiners : fleet.robots).push_back(d);
    (member.joins_later ? result->joiners : result->robots).push_back(std::move(info));
    if (options.progress) {
      options.progress(fmt::format("[data] {} ({}{}): {} training, {} validation samples",
                                   member.id, member.environment,
                                   member.joins_later ? ", joins later" : "", d->train_rows.size(),
                                   d->validation_rows.size()));
    }
  }
  RETURN_IF_ERROR(SetScoreLossWeights(options, &fleet, result).WithContext("the score's loss weights"));
  if (fleet.robots.size() < 2) {
    return InvalidArgumentError(
        fmt::format("fleet {} has {} robots that train from the start; federated learning needs 2",
                    options.data_dir, fleet.robots.size()));
  }
  if (options.progress) {
    options.progress(fmt::format(
        "[data] {} robots + {} joining, embedded in {:.1f} s", fleet.robots.size(),
        fleet.joiners.size(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()));
  }
  return fleet;
}

}  // namespace fedec::experiment
