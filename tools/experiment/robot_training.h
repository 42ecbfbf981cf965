// Training and scoring one model the way fedec-robot does it (robot_daemon.cc
// TrainLocally / EvaluateAndLog): models::Trainer over a training split with the robot's
// batch size and learning rate, no held-out split inside the trainer (the robot's own
// validation rows are the held-out set), and the validation loss of a robot as the mean
// loss over its validation rows in evaluation mode.
//
// Thread-safety: not thread-safe (the model is trained in place; the nn pool is shared).
#ifndef FEDEC_TOOLS_EXPERIMENT_ROBOT_TRAINING_H_
#define FEDEC_TOOLS_EXPERIMENT_ROBOT_TRAINING_H_

#include <cstdint>
#include <functional>
#include <string>

#include "common/base/statusor.h"
#include "common/data/sample.h"
#include "common/models/model.h"
#include "common/models/presets.h"
#include "common/models/trainer.h"
#include "tools/experiment/robot_data.h"

namespace fedec::experiment {

struct TrainSettings {
  int batch = 16;               // fedec-robot's default.
  double learning_rate = 1e-4;  // fedec-robot's default (the reference's Adam lr).
};

// Trains `model` in place for `epochs` epochs over `source`; `seed` drives the shuffle and
// the augmentation. Errors are the Trainer's (a bad sample, a non-finite loss).
StatusOr<models::TrainReport> TrainEpochs(models::Model* model, const models::PresetInfo& preset,
                                          const data::SampleSource& source, int epochs,
                                          uint64_t seed, const TrainSettings& settings);

// The mean loss of `model` over `robot`'s validation rows, with the experiment's fixed
// loss weights (RobotData::score_loss_weights; training sets the robot's own again).
StatusOr<double> ValidationLoss(models::Model* model, const models::PresetInfo& preset,
                                const RobotData& robot);

// The training seed fedec-robot uses in a round after `rounds_done` rounds.
inline uint64_t RobotRoundSeed(int64_t rounds_done) {
  return static_cast<uint64_t>(rounds_done) * 1000 + kRobotSplitSeed;
}

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_ROBOT_TRAINING_H_
