// RunClusteredFl: the clustered-FL methods Fed-EC competes with, run on the experiment's
// simulated robots with the same budget, training, seeds, update codec and aggregation
// as the FedAvg and Fed-EC runs (federated_run.h):
//   ifca  IFCA (Ghosh, Chung, Yin and Ramchandran, "An Efficient Framework for Clustered
//         Federated Learning", NeurIPS 2020; model averaging variant): the server keeps
//         k cluster models (model 0 is every mode's initial model, model c is initialised
//         from seed init_seed + c) and sends all k down each round; each robot scores
//         them on its training split, takes the one with the lowest loss, trains E epochs
//         from it and uploads its update against it; the server averages each model over
//         the robots that chose it (a model nobody chose stays). The robot holds and is
//         scored with the new model of the cluster it chose.
//   cfl   CFL (Sattler et al. 2020, cfl_partition.h): one cluster at first; every robot
//         trains from its cluster's model and uploads its update; a cluster whose updates
//         pass the split test (after the warm-up rounds) is bipartitioned by the cosine
//         similarity of its updates, recursively over the rounds; each cluster's model is
//         the sample-weighted mean of its members' models.
// What is shared with fedec-server: the robots' update encoding (robot::EncodeUpdate,
// delta against the model each robot trained from), the blob format both ways (cluster
// models fp32 + zlib level 1, as the server's cluster models), proto::ApplyDelta and
// server::ClusterAggregator's sample-weighted mean. What is not: the server's Federation
// (its state store, update validation, round closing and the MODEL message framing):
// these methods need the server to keep k models (IFCA) or a partition of update
// directions (CFL) that fedec-server does not have. Bytes are the blobs' sizes, as the
// inproc transport counts them for FedAvg and Fed-EC: up, one update per robot per
// round; down, k models (IFCA) or one (CFL) per robot per round.
//
// Thread-safety: not thread-safe; runs on the calling thread (the nn pool trains).
#ifndef FEDEC_TOOLS_EXPERIMENT_CLUSTERED_FL_RUN_H_
#define FEDEC_TOOLS_EXPERIMENT_CLUSTERED_FL_RUN_H_

#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/models/presets.h"
#include "tools/experiment/federated_run.h"
#include "tools/experiment/robot_data.h"

namespace fedec::experiment {

struct ClusteredFlOptions {
  std::string method = "ifca";  // ifca | cfl
  int ifca_models = 3;          // k.
  // CFL: the split test (cfl_partition.h) starts after this many rounds; a cluster needs
  // more than cfl_min_members robots to split.
  int cfl_warmup_rounds = 5;
  double cfl_split_ratio = 0.25;
  int cfl_min_members = 2;
  FederatedOptions fl;  // rounds, local_epochs, codec, train, init_seed, progress.
};

// FederatedResult as RunFederated fills it (no joiners); clusters[i] is the cluster the
// robot was in during the last round (IFCA: its choice; CFL: its partition group).
// Errors: a training or codec failure, bad options (INVALID_ARGUMENT naming the value).
StatusOr<FederatedResult> RunClusteredFl(const std::vector<const RobotData*>& robots,
                                         const models::PresetInfo& preset,
                                         const ClusteredFlOptions& options);

// IFCA's choice: the index of the lowest loss (ties: the lowest index). REQUIRES non-empty.
int LowestLossIndex(const std::vector<double>& losses);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_CLUSTERED_FL_RUN_H_
