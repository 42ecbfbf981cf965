// RunFederated: FedAvg or Fed-EC run for real over a FederationLink, each simulated robot
// doing what fedec-robot does in a round (robot_daemon_loop.cc):
//   1. train `local_epochs` epochs on its training split from the model it holds
//      (robot_training.h, the daemon's seed for the round);
//   2. encode the update with the robot's codec (robot::EncodeUpdate: a delta against
//      the last cluster model it installed, top-k with error feedback for `topk`);
//   3. upload it with its sample count and mean embedding (proto::MakeUploadBegin);
//   4. when every robot is in, fetch its result: install the cluster model (it becomes
//      the delta base), or keep its own model when it is noise;
//   5. score the model it now holds on its validation split.
// Every robot starts from the same initial model (models::MakeModel(preset, init_seed)),
// as fedec-robot's init_seed makes it. After the last round the robots that join later
// send JOIN with their embedding and are handed a model (or none: noise).
//
// Whether the run is FedAvg or Fed-EC is the server's business (FedEcOptions::
// single_cluster in the link's federation); the robots do the same either way.
//
// Thread-safety: not thread-safe; runs on the calling thread (the nn pool trains).
#ifndef FEDEC_TOOLS_EXPERIMENT_FEDERATED_RUN_H_
#define FEDEC_TOOLS_EXPERIMENT_FEDERATED_RUN_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/models/presets.h"
#include "common/tensor/model_state.h"
#include "robot/update_encoder.h"
#include "tools/experiment/federation_link.h"
#include "tools/experiment/robot_data.h"
#include "tools/experiment/robot_training.h"

namespace fedec::experiment {

struct FederatedOptions {
  int rounds = 10;
  int local_epochs = 1;
  robot::UpdateCodecOptions codec;
  TrainSettings train;
  uint64_t init_seed = 1;
  // Stop after the first round whose average validation loss is at or below this (the
  // E sweep only needs the rounds to its target).
  std::optional<double> stop_at_loss;
  // One line per round ("round 3/10: ..."); null for silence.
  std::function<void(const std::string&)> progress;
};

struct FederatedResult {
  // val_loss[round][robot]: after round round+1, the model robot holds on its validation
  // split, robots in input order.
  std::vector<std::vector<double>> val_loss;
  std::vector<tensor::ModelState> models;   // What each robot holds at the end.
  std::vector<int> clusters;                // Last round's cluster id, kNoiseCluster = noise.
  std::vector<uint64_t> upload_bytes;       // Per robot, over every round.
  std::vector<uint64_t> download_bytes;     // Per robot: the model blobs it was sent.
  std::vector<uint64_t> first_round_bytes;  // Round 1: whole models (no base yet).
  // Per joining robot: the model it was handed (nullopt: noise, it keeps the initial
  // model) and its cluster id.
  std::vector<std::optional<tensor::ModelState>> join_models;
  std::vector<int> join_clusters;
  double seconds = 0;
};

// REQUIRES: robots non-empty; the link's federation expects exactly robots.size()
// robots. Errors: a training failure, an upload the server refuses, a protocol failure.
StatusOr<FederatedResult> RunFederated(const std::vector<const RobotData*>& robots,
                                       const std::vector<const RobotData*>& joiners,
                                       const models::PresetInfo& preset, FederationLink* link,
                                       const FederatedOptions& options);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_FEDERATED_RUN_H_
