#include "server/fed_ec_round.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include "common/base/stats.h"
#include "common/fl/cluster_identity.h"
#include "common/fl/dbscan.h"
#include "common/fl/eps_auto.h"
#include "common/fl/eps_gap.h"
#include "common/fl/eps_silhouette.h"
#include "common/fl/pairwise_distance.h"
#include "fmt/format.h"

namespace fedec::server {
namespace {

// eps by the options' rule; an error when every embedding is identical.
StatusOr<double> ChosenEps(const FedEcOptions& options, const fl::PointMatrix& points) {
  const bool small = points.rows >= 2 && points.rows <= fl::kGapRuleMaxPoints;
  if (options.eps_rule == EpsRule::kGap && small) {
    ASSIGN_OR_RETURN(fl::GapEpsChoice choice, fl::ChooseEpsByGap(points, options.min_pts));
    return choice.eps;
  }
  if (options.eps_rule == EpsRule::kSilhouette && small) {
    ASSIGN_OR_RETURN(fl::SilhouetteEpsChoice choice,
                     fl::ChooseEpsBySilhouette(points, options.min_pts));
    return choice.eps;
  }
  ASSIGN_OR_RETURN(fl::EpsChoice choice, fl::ChooseEps(points, options.min_pts, options.threads));
  return choice.eps;
}

// Fills the labels of `c` (whose points are set) by the options' rule.
Status Cluster(const FedEcOptions& options, RoundClustering& c) {
  const int64_t rows = static_cast<int64_t>(c.robot_index.size());
  auto all_in_one = [&c, rows] {
    c.dbscan.labels.assign(rows, 0);
    c.dbscan.is_core.assign(rows, 1);
    c.dbscan.num_clusters = 1;
  };
  if (options.single_cluster) {
    c.single_cluster = true;
    all_in_one();
    return OkStatus();
  }
  fl::PointMatrix points{c.points.data(), rows, c.dim};
  if (options.eps) {
    c.eps = *options.eps;
  } else if (rows < options.min_pts) {
    // Too few robots for a k-distance curve: each one is noise by definition.
    c.dbscan.labels.assign(rows, fl::kNoise);
    c.dbscan.is_core.assign(rows, 0);
    c.dbscan.noise_points = rows;
    return OkStatus();
  } else {
    StatusOr<double> eps = ChosenEps(options, points);
    if (!eps.ok()) {
      // Every embedding identical: one cluster is the only sensible reading.
      c.single_cluster = true;
      all_in_one();
      return OkStatus();
    }
    c.eps = *eps;
  }
  fl::DbscanOptions dbscan{c.eps, options.min_pts, options.threads};
  ASSIGN_OR_RETURN(c.dbscan, fl::Dbscan(points, dbscan));
  return OkStatus();
}

// Records a clustered robot's outcome: a member of cluster `label`, or its rejection.
void Admit(const RobotRoundInput& robot, int label, const Status& s, RobotOutcome& outcome,
           std::map<int, ClusterResult>& clusters) {
  if (!s.ok()) {
    outcome.rejection = s;
    return;
  }
  outcome.cluster = label;
  ClusterResult& c = clusters[label];
  c.cluster = label;
  c.members.push_back(robot.robot_id);
  c.total_samples += robot.num_samples;
}

}  // namespace

StatusOr<RoundClustering> ClusterRobots(const std::vector<RobotRoundInput>& robots,
                                        const FedEcOptions& options,
                                        std::vector<Status>* rejections) {
  if (robots.empty()) return InvalidArgumentError("Fed-EC round with no robots");
  if (options.min_pts < 1) {
    return InvalidArgumentError(fmt::format("min_pts = {} must be >= 1", options.min_pts));
  }
  RoundClustering clustering;
  clustering.dim = options.embedding_limits.dim;
  rejections->assign(robots.size(), OkStatus());
  for (size_t i = 0; i < robots.size(); ++i) {
    const RobotRoundInput& r = robots[i];
    Status s = fl::ValidateEmbedding(r.robot_id, r.embedding, options.embedding_limits);
    const int64_t cap = options.update_limits.max_num_samples;
    if (s.ok() && (r.num_samples < 1 || r.num_samples > cap)) {
      s = InvalidArgumentError(fmt::format("update from {}: num_samples {} outside [1, {}]",
                                           r.robot_id, r.num_samples, cap));
    }
    if (!s.ok()) {
      (*rejections)[i] = s;
      continue;
    }
    clustering.robot_index.push_back(i);
    clustering.points.insert(clustering.points.end(), r.embedding.begin(), r.embedding.end());
  }
  if (!clustering.robot_index.empty()) RETURN_IF_ERROR(Cluster(options, clustering));
  return clustering;
}

namespace {

// The averaging phase of a round: every clustered robot's upload loaded, validated and
// added to its cluster's aggregator, in windows of 2 x `threads` uploads. A window is
// loaded and validated in parallel, then averaged in parallel over clusters and tensor
// slices, in the window's order (cluster_aggregator.h), so that at most a window of
// decoded uploads is held besides the clusters' sums.
class RoundAveraging {
 public:
  RoundAveraging(const std::vector<RobotRoundInput>& robots, const ModelLoader& load,
                 const FedEcOptions& options, const RoundClustering& clustering,
                 std::vector<RobotOutcome>* outcomes)
      : robots_(robots),
        load_(load),
        options_(options),
        clustering_(clustering),
        outcomes_(*outcomes),
        aggregation_{options.aggregation, options.trim_fraction, options.clip_delta_l2_norm} {
    for (size_t v = 0; v < clustering.robot_index.size(); ++v) {
      if (clustering.dbscan.labels[v] != fl::kNoise) members_.push_back(v);
    }
  }

  Status AddAll() {
    const size_t window = 2 * static_cast<size_t>(std::max(1, options_.threads));
    for (size_t w = 0; w < members_.size(); w += window) {
      RETURN_IF_ERROR(AddWindow(w, std::min(window, members_.size() - w)));
    }
    return OkStatus();
  }

  // The clusters' models, by label.
  StatusOr<std::vector<ClusterResult>> Finish() {
    std::vector<ClusterResult> out;
    for (auto& [label, c] : clusters_) {
      const auto& averager = averagers_.at(label);
      ASSIGN_OR_RETURN(c.model, averager->Result());
      c.clipped_updates = averager->clipped_count();
      out.push_back(std::move(c));
    }
    return out;
  }

 private:
  size_t Input(size_t m) const { return clustering_.robot_index[members_[m]]; }
  int Label(size_t m) const { return clustering_.dbscan.labels[members_[m]]; }

  // Members [w, w + n).
  Status AddWindow(size_t w, size_t n) {
    std::vector<StatusOr<LoadedModel>> loaded(n, InternalError("not loaded"));
    std::vector<Status> checks(n);
    ParallelFor(options_.threads, n, [&](size_t k) {
      const size_t i = Input(w + k);
      loaded[k] = load_(i);
      if (!loaded[k].ok()) return;
      const tensor::ModelState& base = loaded[k]->base ? *loaded[k]->base : loaded[k]->model;
      checks[k] = fl::ValidateUpdate(robots_[i].robot_id, loaded[k]->model, robots_[i].num_samples,
                                     base, options_.update_limits);
    });
    std::vector<MeanInput> means;
    std::vector<size_t> mean_members;
    for (size_t k = 0; k < n; ++k) {
      const size_t i = Input(w + k);
      if (!loaded[k].ok()) return loaded[k].status();
      Status s = checks[k];
      auto& averager = averagers_[Label(w + k)];
      if (s.ok() && averager == nullptr) {
        const tensor::ModelState& base = loaded[k]->base ? *loaded[k]->base : loaded[k]->model;
        averager = std::make_unique<ClusterAggregator>(base, aggregation_);
      }
      if (s.ok() && averager->is_mean()) {
        means.push_back(
            {averager.get(), &loaded[k]->model, static_cast<double>(robots_[i].num_samples)});
        mean_members.push_back(w + k);
        continue;
      }
      if (s.ok()) {
        s = averager->Add(std::move(loaded[k]->model), static_cast<double>(robots_[i].num_samples));
      }
      Admit(robots_[i], Label(w + k), s, outcomes_[i], clusters_);
    }
    std::vector<Status> added = AccumulateMeans(means, options_.threads);
    for (size_t j = 0; j < means.size(); ++j) {
      const size_t m = mean_members[j];
      Admit(robots_[Input(m)], Label(m), added[j], outcomes_[Input(m)], clusters_);
    }
    return OkStatus();
  }

  const std::vector<RobotRoundInput>& robots_;
  const ModelLoader& load_;
  const FedEcOptions& options_;
  const RoundClustering& clustering_;
  std::vector<RobotOutcome>& outcomes_;
  const AggregationOptions aggregation_;
  std::vector<size_t> members_;  // Indices into robot_index of the clustered robots, in order.
  std::map<int, std::unique_ptr<ClusterAggregator>> averagers_;
  std::map<int, ClusterResult> clusters_;
};

}  // namespace

StatusOr<FedEcRoundResult> RunFedEcRound(const std::vector<RobotRoundInput>& robots,
                                         const ModelLoader& load, const FedEcOptions& options) {
  if (!(options.trim_fraction >= 0 && options.trim_fraction < 0.5)) {
    return InvalidArgumentError(
        fmt::format("trim_fraction = {} is not in [0, 0.5)", options.trim_fraction));
  }
  FedEcRoundResult result;
  std::vector<Status> rejections;
  const auto cluster_start = std::chrono::steady_clock::now();
  ASSIGN_OR_RETURN(result.clustering, ClusterRobots(robots, options, &rejections));
  result.cluster_seconds = base::SecondsSince(cluster_start);
  const auto average_start = std::chrono::steady_clock::now();
  result.robots.resize(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) {
    result.robots[i].robot_id = robots[i].robot_id;
    result.robots[i].rejection = rejections[i];
  }
  RoundAveraging averaging(robots, load, options, result.clustering, &result.robots);
  RETURN_IF_ERROR(averaging.AddAll());
  ASSIGN_OR_RETURN(result.clusters, averaging.Finish());
  result.average_seconds = base::SecondsSince(average_start);
  return result;
}

namespace {

double Distance(const float* a, const float* b, int dim) {
  return std::sqrt(fl::ExactSquaredDistance(a, b, dim));
}

// The smallest distance between a member of cluster `label` and a member of another.
double Separation(const RoundClustering& c, int label) {
  const std::vector<int>& labels = c.dbscan.labels;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != label) continue;
    for (size_t j = 0; j < labels.size(); ++j) {
      if (labels[j] == label || labels[j] == fl::kNoise) continue;
      best = std::min(best, Distance(&c.points[i * c.dim], &c.points[j * c.dim], c.dim));
    }
  }
  return best;
}

}  // namespace

StatusOr<JoinDecision> DecideJoin(const RoundClustering& clustering,
                                  std::span<const float> embedding) {
  JoinDecision d;
  d.eps = clustering.eps;
  d.nearest_core_distance = d.nearest_distance = std::numeric_limits<double>::infinity();
  if (clustering.robot_index.empty()) return d;
  const int64_t rows = static_cast<int64_t>(clustering.robot_index.size());
  fl::PointMatrix points{clustering.points.data(), rows, clustering.dim};
  ASSIGN_OR_RETURN(int label, fl::AssignJoin(embedding, points, clustering.dbscan, clustering.eps));
  int64_t nearest = 0;
  for (int64_t i = 0; i < rows; ++i) {
    const double dist = Distance(embedding.data(), points.Row(i), clustering.dim);
    if (dist < d.nearest_distance) d.nearest_distance = dist, nearest = i;
    if (clustering.dbscan.is_core[i])
      d.nearest_core_distance = std::min(d.nearest_core_distance, dist);
  }
  if (clustering.single_cluster) {
    d.label = 0;
    return d;
  }
  if (label != fl::kNoise) {
    d.label = label;
    d.within_eps = true;
    return d;
  }
  const int candidate = clustering.dbscan.labels[nearest];
  if (clustering.dbscan.num_clusters < 2 || candidate == fl::kNoise) return d;
  d.join_radius = Separation(clustering, candidate) / 2;
  if (d.nearest_distance <= d.join_radius) d.label = candidate;
  return d;
}

StatusOr<int> JoinLabel(const RoundClustering& clustering, std::span<const float> embedding) {
  ASSIGN_OR_RETURN(JoinDecision d, DecideJoin(clustering, embedding));
  return d.label;
}

}  // namespace fedec::server
