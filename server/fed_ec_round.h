// RunFedEcRound: the server's work when a round closes (paper Algorithm 1, lines 8-14):
// validate what each robot sent, cluster the robots by their mean embeddings with DBSCAN,
// and average the models inside each cluster weighted by sample count. Noise robots (and
// robots whose upload fails validation) get no cluster model: they keep their own.
// FedAvg is the same round with every valid robot in one cluster (`single_cluster`).
//
// Models are pulled one at a time through a loader and folded into their cluster's
// streaming average, so memory holds one accumulator per cluster plus one model in
// flight, never one model per robot; noise robots' models are not loaded at all. With
// `aggregation` = median or trimmed mean a cluster's valid models are all held until the
// cluster's model is computed (cluster size x model size; see cluster_aggregator.h).
// Cluster numbers here are DBSCAN's (0..k-1, in order of discovery); keeping identities
// stable across rounds is the caller's (the cluster registry's) business.
//
// Thread-safety: a pure function of its inputs; the loader is called from the calling
// thread only.
#ifndef FEDEC_SERVER_FED_EC_ROUND_H_
#define FEDEC_SERVER_FED_EC_ROUND_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/fl/dbscan.h"
#include "common/fl/update_validation.h"
#include "common/tensor/model_state.h"
#include "server/cluster_aggregator.h"

namespace fedec::server {

struct RobotRoundInput {
  std::string robot_id;
  std::vector<float> embedding;
  int64_t num_samples = 0;
};

// One robot's uploaded model, decoded to a full model, and the model it trained from
// (what its delta was taken against): the delta-norm bound is measured between the two.
// The base is shared (it is a cluster model, the same for many robots); null for a full
// upload, whose base is unknown, so that the delta bound does not apply.
struct LoadedModel {
  tensor::ModelState model;
  std::shared_ptr<const tensor::ModelState> base;
};
using ModelLoader = std::function<StatusOr<LoadedModel>(size_t robot_index)>;

// How eps is chosen when FedEcOptions::eps is not set: the knee of the k-distance curve
// (fl::ChooseEps, `--eps auto`), the largest jump in the linkage distances
// (fl::ChooseEpsByGap, `--eps gap`) or the linkage cut of the highest mean silhouette
// (fl::ChooseEpsBySilhouette, `--eps silhouette`); above fl::kGapRuleMaxPoints robots the
// last two fall back to the knee rule.
enum class EpsRule { kKnee, kGap, kSilhouette };

struct FedEcOptions {
  std::optional<double> eps;  // nullopt: chosen by eps_rule.
  EpsRule eps_rule = EpsRule::kKnee;
  int min_pts = 2;
  bool single_cluster = false;  // FedAvg: one cluster of every valid robot, no DBSCAN.
  fl::UpdateLimits update_limits;
  fl::EmbeddingLimits embedding_limits;
  double clip_delta_l2_norm = 0;  // Per-update clipping inside a cluster; 0 = off.
  // The rule inside a cluster (cluster_aggregator.h). The robust ones hold every model of
  // a cluster at once instead of one accumulator.
  AggregationRule aggregation = AggregationRule::kMean;
  double trim_fraction = 0.1;  // kTrimmedMean: fraction cut at each end, in [0, 0.5).
  int threads = 2;
};

inline constexpr int kNoCluster = -1;

struct RobotOutcome {
  std::string robot_id;
  int cluster = kNoCluster;  // kNoCluster: noise, or rejected when !rejection.ok().
  Status rejection;          // Why the robot's upload was not used, if it was not.
};

struct ClusterResult {
  int cluster = 0;
  std::vector<std::string> members;  // Robots averaged into the model, input order.
  int64_t total_samples = 0;
  int64_t clipped_updates = 0;
  tensor::ModelState model;
};

// How the valid robots were clustered: what a joining robot's embedding is compared
// against, and what cluster identities are matched from.
struct RoundClustering {
  double eps = 0;               // The radius used (0 for single_cluster).
  bool single_cluster = false;
  int dim = 0;
  std::vector<size_t> robot_index;  // Input index of each clustered point.
  std::vector<float> points;        // Their embeddings, row-major, dim floats each.
  fl::DbscanResult dbscan;          // Per point: label (or noise) and core flag.
};

struct FedEcRoundResult {
  std::vector<RobotOutcome> robots;  // One per input, in input order.
  std::vector<ClusterResult> clusters;
  RoundClustering clustering;
  // Wall time of the two phases (a measurement for metrics, not policy): validating and
  // clustering the embeddings; loading, validating and averaging the models.
  double cluster_seconds = 0;
  double average_seconds = 0;
};

// Validates the robots' embeddings and sample counts and clusters the valid ones, without
// touching any model (what recovery and the join index need). `rejections` gets one
// status per input (OK for the robots that were clustered).
StatusOr<RoundClustering> ClusterRobots(const std::vector<RobotRoundInput>& robots,
                                        const FedEcOptions& options,
                                        std::vector<Status>* rejections);

// INVALID_ARGUMENT only for an empty input or bad options; a bad robot is an outcome,
// not an error. An error from the loader fails the whole round (disk trouble is not a
// robot's fault, and a round must not be half-aggregated).
StatusOr<FedEcRoundResult> RunFedEcRound(const std::vector<RobotRoundInput>& robots,
                                         const ModelLoader& load,
                                         const FedEcOptions& options);

// Where a joining robot goes (paper Algorithm 1, the new robot's JOIN), in two steps:
//   1. DBSCAN's own rule: the cluster of its nearest core point within eps.
//   2. Otherwise, with two clusters or more: the cluster C of its nearest clustered robot,
//      if that robot is its nearest robot of all (no noise robot is nearer) and it lies
//      within half of C's separation from the other clusters (the smallest distance
//      between a member of C and a member of another cluster). Within that radius the
//      triangle inequality makes C the nearest cluster whatever the direction, so the
//      assignment is unambiguous; a robot of an environment no cluster covers lies
//      farther out and stays noise.
// Why step 2: eps is the radius that forms clusters from the robots of the round, chosen
// (by --eps auto) at the scale of the tightest neighbours, or (silhouette, gap) inside
// the jump between environments; a robot's mean embedding is a noisy sample of its
// environment, so a new robot of a known environment can lie a little farther from the
// nearest member than eps although it is many times closer to that cluster than to any
// other (the distances on the default fleet are in
// docs/experiment.md, "What the runs say", point 2).
struct JoinDecision {
  int label = kNoCluster;  // This round's cluster number, or kNoCluster (noise).
  bool within_eps = false;  // Step 1 placed it; otherwise step 2 did, or nothing.
  double eps = 0;
  double nearest_core_distance = 0;  // To the nearest core point (infinity: none).
  double nearest_distance = 0;       // To the nearest clustered or noise robot.
  double join_radius = 0;  // Step 2's half-separation of the candidate cluster (0: none).
};

// The JoinDecision for `embedding`. In a single-cluster (FedAvg) round every robot joins
// the one cluster. INVALID_ARGUMENT for an embedding of the wrong length or with
// non-finite values.
StatusOr<JoinDecision> DecideJoin(const RoundClustering& clustering,
                                  std::span<const float> embedding);

// DecideJoin's label.
StatusOr<int> JoinLabel(const RoundClustering& clustering, std::span<const float> embedding);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_FED_EC_ROUND_H_
