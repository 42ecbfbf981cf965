#include "server/fed_ec_round.h"

#include <map>
#include <memory>

#include "common/fl/dbscan.h"
#include "common/fl/eps_auto.h"
#include "common/fl/pairwise_distance.h"
#include "common/fl/weighted_average.h"
#include "fmt/format.h"

namespace fedec::server {
namespace {

// Labels of the valid robots (by their index among the valid ones) and the eps used.
struct Clustering {
  std::vector<int> labels;
  std::vector<uint8_t> is_core;
  double eps = 0;
};

StatusOr<Clustering> Cluster(const std::vector<float>& flat, int64_t rows, int dim,
                             const FedEcOptions& options) {
  Clustering c;
  if (options.single_cluster) {
    c.labels.assign(rows, 0);
    c.is_core.assign(rows, 1);
    return c;
  }
  fl::PointMatrix points{flat.data(), rows, dim};
  if (options.eps) {
    c.eps = *options.eps;
  } else if (rows < options.min_pts) {
    // Too few robots for a k-distance curve: each one is noise by definition.
    c.labels.assign(rows, fl::kNoise);
    c.is_core.assign(rows, 0);
    return c;
  } else {
    StatusOr<fl::EpsChoice> choice = fl::ChooseEps(points, options.min_pts, options.threads);
    if (!choice.ok()) {
      // All embeddings identical: one cluster is the only sensible reading.
      c.labels.assign(rows, 0);
      c.is_core.assign(rows, 1);
      return c;
    }
    c.eps = choice->eps;
  }
  fl::DbscanOptions dbscan{c.eps, options.min_pts, options.threads};
  ASSIGN_OR_RETURN(fl::DbscanResult result, fl::Dbscan(points, dbscan));
  c.labels = std::move(result.labels);
  c.is_core = std::move(result.is_core);
  return c;
}

}  // namespace

StatusOr<FedEcRoundResult> RunFedEcRound(const std::vector<RobotRoundInput>& robots,
                                         const ModelLoader& load,
                                         const FedEcOptions& options) {
  if (robots.empty()) return InvalidArgumentError("Fed-EC round with no robots");
  if (options.min_pts < 1) {
    return InvalidArgumentError(fmt::format("min_pts = {} must be >= 1", options.min_pts));
  }
  FedEcRoundResult result;
  result.robots.resize(robots.size());
  std::vector<size_t> valid;  // Input indices of robots with a valid embedding.
  std::vector<float> flat;
  for (size_t i = 0; i < robots.size(); ++i) {
    const RobotRoundInput& r = robots[i];
    result.robots[i].robot_id = r.robot_id;
    Status s = fl::ValidateEmbedding(r.robot_id, r.embedding, options.embedding_limits);
    if (s.ok() && (r.num_samples < 1 || r.num_samples > options.update_limits.max_num_samples)) {
      s = InvalidArgumentError(fmt::format("update from {}: num_samples {} outside [1, {}]",
                                           r.robot_id, r.num_samples,
                                           options.update_limits.max_num_samples));
    }
    if (!s.ok()) {
      result.robots[i].rejection = s;
      continue;
    }
    valid.push_back(i);
    flat.insert(flat.end(), r.embedding.begin(), r.embedding.end());
  }
  if (valid.empty()) return result;
  const int dim = options.embedding_limits.dim;
  ASSIGN_OR_RETURN(Clustering clustering,
                   Cluster(flat, static_cast<int64_t>(valid.size()), dim, options));
  result.eps = clustering.eps;

  std::map<int, std::unique_ptr<fl::WeightedAverager>> averagers;
  std::map<int, ClusterResult> clusters;
  for (size_t v = 0; v < valid.size(); ++v) {
    const size_t i = valid[v];
    const int label = clustering.labels[v];
    if (label == fl::kNoise) continue;
    ASSIGN_OR_RETURN(LoadedModel loaded, load(i));
    Status s = fl::ValidateUpdate(robots[i].robot_id, loaded.model, robots[i].num_samples,
                                  loaded.base, options.update_limits);
    auto& averager = averagers[label];
    if (s.ok() && averager == nullptr) {
      averager = std::make_unique<fl::WeightedAverager>(loaded.base, options.clip_delta_l2_norm);
    }
    if (s.ok()) s = averager->Add(loaded.model, static_cast<double>(robots[i].num_samples));
    if (!s.ok()) {
      result.robots[i].rejection = s;
      continue;
    }
    result.robots[i].cluster = label;
    ClusterResult& c = clusters[label];
    c.cluster = label;
    c.members.push_back(robots[i].robot_id);
    c.total_samples += robots[i].num_samples;
    if (clustering.is_core[v]) {
      result.core_embeddings.push_back(robots[i].embedding);
      result.core_clusters.push_back(label);
    }
  }
  for (auto& [label, c] : clusters) {
    const auto& averager = averagers.at(label);
    ASSIGN_OR_RETURN(c.model, averager->Result());
    c.clipped_updates = averager->clipped_count();
    result.clusters.push_back(std::move(c));
  }
  return result;
}

int AssignJoiningRobot(const FedEcRoundResult& round, const std::vector<float>& embedding) {
  if (round.eps == 0) {  // A single-cluster (FedAvg) round: everyone gets the one model.
    return round.clusters.empty() ? kNoCluster : round.clusters.front().cluster;
  }
  int best_cluster = kNoCluster;
  double best = 0;
  const double eps2 = round.eps * round.eps;
  for (size_t k = 0; k < round.core_embeddings.size(); ++k) {
    const auto& core = round.core_embeddings[k];
    if (core.size() != embedding.size()) continue;
    double d2 = fl::ExactSquaredDistance(core.data(), embedding.data(),
                                         static_cast<int>(embedding.size()));
    if (d2 <= eps2 && (best_cluster == kNoCluster || d2 < best)) {
      best = d2;
      best_cluster = round.core_clusters[k];
    }
  }
  return best_cluster;
}

}  // namespace fedec::server
