// The two baselines of the paper, trained the way the robots train (robot_training.h):
//   Local    each robot alone on its own training split;
//   Central  one model on the union of every robot's training split (all the data
//            uploaded to one place).
// Both run `epochs` epochs (the paper: as many epochs as the FL modes have rounds), one
// Trainer call per epoch with the robot's seed of that round, as a robot that cannot
// reach its server trains one epoch at a time; after every epoch each robot's model is
// scored on the robot's own validation split. Every model starts from the same initial
// model as the FL modes (models::MakeModel(preset, init_seed)).
//
// Thread-safety: not thread-safe; runs on the calling thread (the nn pool trains).
#ifndef FEDEC_TOOLS_EXPERIMENT_BASELINE_RUNS_H_
#define FEDEC_TOOLS_EXPERIMENT_BASELINE_RUNS_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/models/presets.h"
#include "common/tensor/model_state.h"
#include "tools/experiment/robot_data.h"
#include "tools/experiment/robot_training.h"

namespace fedec::experiment {

struct BaselineOptions {
  int epochs = 10;
  TrainSettings train;
  uint64_t init_seed = 1;
  std::function<void(const std::string&)> progress;  // One line per robot or epoch.
};

struct BaselineResult {
  // val_loss[epoch][robot]: each robot's validation loss after epoch epoch+1.
  std::vector<std::vector<double>> val_loss;
  // Local: one model per robot, input order. Central: the one central model.
  std::vector<tensor::ModelState> models;
  int64_t train_samples = 0;  // Central: the union's size; Local: the sum of the splits.
  double seconds = 0;
};

StatusOr<BaselineResult> RunLocal(const std::vector<const RobotData*>& robots,
                                  const models::PresetInfo& preset, const BaselineOptions& options);
StatusOr<BaselineResult> RunCentral(const std::vector<const RobotData*>& robots,
                                    const models::PresetInfo& preset,
                                    const BaselineOptions& options);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_BASELINE_RUNS_H_
