// ClusterRound: one Fed-EC round of a fleet run in this process the way fedec-robot and
// fedec-server run it, for the adaptation scenario (adaptation.h), in which one robot's
// run joins its data before the round. Each member:
//   1. trains `train.epochs` epochs from the model it holds on its data (models::Trainer,
//      the robot daemon's settings: no held-out split, augmentation on);
//   2. encodes its update with the robot's codec (robot::EncodeUpdate; the federation is
//      new, so there is no base and the whole model is sent, as in a fleet's first round);
//   3. uploads it with its sample count and mean embedding (proto::MakeUploadBegin) to a
//      server::Federation over its own StateStore in `state_dir`: the server's validation,
//      DBSCAN over the embeddings, and the sample-weighted average within each cluster;
//   4. once every member is in (the round closes all-in), fetches its result and installs
//      its cluster's model; a member the server puts in noise keeps its own model.
// Nothing of this is the nav code's: it is the server's Federation and the robot's codec.
//
// Thread-safety: not thread-safe; runs on the calling thread (the nn pool trains).
#ifndef FEDEC_TOOLS_NAV_CLUSTER_ROUND_H_
#define FEDEC_TOOLS_NAV_CLUSTER_ROUND_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/data/sample.h"
#include "common/models/presets.h"
#include "common/models/trainer.h"
#include "common/tensor/model_state.h"
#include "robot/update_encoder.h"

namespace fedec::nav {

struct RoundMember {
  std::string id;                            // A valid robot id ("robot-01").
  const data::SampleSource* data = nullptr;  // What it trains on in this round.
  std::vector<float> embedding;              // Its mean embedding (what the server clusters).
  tensor::ModelState model;                  // What it holds; its cluster's model afterwards.
};

struct ClusterRoundOptions {
  models::TrainOptions train;  // epochs, batch, learning rate, seed (per member: + index).
  robot::UpdateCodecOptions codec;
  std::string eps = "auto";  // The server's DBSCAN eps and minPts (server_config.h).
  int min_pts = 2;
  std::string state_dir;  // The federation's durable state (created; must be new).
  std::function<void(const std::string&)> progress;  // One line per member; may be null.
};

struct ClusterRoundResult {
  std::vector<int> clusters;           // Per member; proto::kNoiseCluster for noise.
  std::vector<double> train_loss;      // Of each member's last epoch.
  std::vector<uint64_t> upload_bytes;  // Each member's encoded update.
  double seconds = 0;
};

// REQUIRES: at least two members, each with data and a model of `preset`'s layout, and
// embeddings of one size. Errors: a training failure, an update the server refuses, the
// round not closing.
StatusOr<ClusterRoundResult> RunClusterRound(const models::PresetInfo& preset,
                                             const ClusterRoundOptions& options,
                                             std::vector<RoundMember>* members);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_CLUSTER_ROUND_H_
