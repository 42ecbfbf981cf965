// The parts RunExperiment is made of (experiment.cc, experiment_fleet.cc,
// experiment_fl.cc, experiment_sweeps.cc); not an API.
//
// Thread-safety: as experiment.h.
#ifndef FEDEC_TOOLS_EXPERIMENT_EXPERIMENT_INTERNAL_H_
#define FEDEC_TOOLS_EXPERIMENT_EXPERIMENT_INTERNAL_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/models/presets.h"
#include "tools/experiment/experiment.h"
#include "tools/experiment/federated_run.h"
#include "tools/experiment/robot_data.h"

namespace fedec::experiment {

// The loaded fleet: every robot's data, the training robots and the joining ones.
struct Fleet {
  models::PresetInfo preset;
  int embedding_dim = 0;
  std::vector<std::unique_ptr<RobotData>> data;
  std::vector<const RobotData*> robots;   // Train from the start.
  std::vector<const RobotData*> joiners;  // Join later.
};

// The trained models RunExperiment saves.
struct ModelSet {
  std::vector<tensor::ModelState> local, fedavg, fedec;  // Per training robot.
  tensor::ModelState central;
  std::vector<tensor::ModelState> join_local;  // Per joiner: trained on its data only.
  std::vector<std::optional<tensor::ModelState>> join_fedavg, join_fedec;  // Handed over.
  std::vector<int> join_clusters;
};

// Reads fleet.json, opens and embeds every robot; fills result's robot tables.
StatusOr<Fleet> LoadFleet(const ExperimentOptions& options, ExperimentResult* result);

// One FedAvg (single_cluster) or Fed-EC run through a fresh federation over the
// configured transport.
struct FlRun {
  std::string name;
  bool single_cluster = false;
  int local_epochs = 1;
  int rounds = 1;
  std::string codec;
  bool joins = false;                  // The joiners join at the end.
  std::optional<double> stop_at_loss;  // See FederatedOptions.
};
StatusOr<FederatedResult> RunFlMode(const Fleet& fleet, const ExperimentOptions& options,
                                    const FlRun& run);
ModeOutcome FromFederated(std::string name, const FederatedResult& fl, int local_epochs);

// The extra modes of options.extra_modes (IFCA, CFL) into result->extra / extra_ipr.
Status RunExtraModes(const Fleet& fleet, ExperimentResult* result);

// result->eps_rules: the server's eps rules and the hand-set eps on the robots' embeddings.
Status CompareEpsRules(const Fleet& fleet, ExperimentResult* result);

// The initial model's average validation loss over the training robots.
StatusOr<double> UntrainedLoss(const Fleet& fleet, const ExperimentOptions& options);

Status RunEpochSweep(const Fleet& fleet, ExperimentResult* result);
Status RunCodecSweep(const Fleet& fleet, ExperimentResult* result);

// Scratch state of the federations: --work-dir, or OUT/work.
std::string WorkDir(const ExperimentOptions& options);
// A progress callback that prefixes its lines with "[what] " (null stays null).
std::function<void(const std::string&)> Prefixed(
    const std::function<void(const std::string&)>& progress, const std::string& what);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_EXPERIMENT_INTERNAL_H_
