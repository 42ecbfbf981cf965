// RunExperiment's clustering report: the server's eps rules side by side on the training
// robots' embeddings, and the untrained model's loss (the floor every mode must beat).
#include "common/fl/adjusted_rand_index.h"
#include "fmt/format.h"
#include "server/fed_ec_round.h"
#include "server/server_config.h"
#include "server/server_daemon.h"
#include "tools/experiment/experiment_internal.h"

namespace fedec::experiment {
namespace {

StatusOr<EpsRuleOutcome> ClusterWith(const Fleet& fleet, const ExperimentOptions& o,
                                     const std::string& rule, const std::string& eps) {
  server::ServerConfig config;
  config.model = o.model;
  config.eps = eps;
  config.min_pts = o.min_pts;
  config.embedding_dim = fleet.embedding_dim;
  ASSIGN_OR_RETURN(server::FederationOptions options, server::FederationOptionsFor(config));
  std::vector<server::RobotRoundInput> inputs;
  std::vector<int> truth;
  for (const RobotData* r : fleet.robots) {
    inputs.push_back({r->member.id, r->embedding, static_cast<int64_t>(r->train_rows.size())});
    truth.push_back(r->environment);
  }
  std::vector<Status> rejections;
  ASSIGN_OR_RETURN(server::RoundClustering c,
                   server::ClusterRobots(inputs, options.fed_ec, &rejections));
  std::vector<int> found(fleet.robots.size(), fl::kNoise);
  for (size_t v = 0; v < c.robot_index.size(); ++v) found[c.robot_index[v]] = c.dbscan.labels[v];
  EpsRuleOutcome out;
  out.rule = rule;
  out.eps = c.eps;
  out.clusters = c.dbscan.num_clusters;
  for (int label : found) out.noise_robots += label == fl::kNoise ? 1 : 0;
  ASSIGN_OR_RETURN(out.ari, fl::AdjustedRandIndex(truth, found));
  return out;
}

}  // namespace

Status CompareEpsRules(const Fleet& fleet, ExperimentResult* result) {
  const ExperimentOptions& o = result->options;
  std::vector<std::pair<std::string, std::string>> rules = {
      {"auto", "auto"}, {"gap", "gap"}, {"silhouette", "silhouette"}};
  if (o.hand_eps > 0) rules.push_back({"hand", fmt::format("{}", o.hand_eps)});
  for (const auto& [rule, eps] : rules) {
    ASSIGN_OR_RETURN(EpsRuleOutcome out, ClusterWith(fleet, o, rule, eps));
    result->eps_rules.push_back(out);
  }
  return OkStatus();
}

StatusOr<double> UntrainedLoss(const Fleet& fleet, const ExperimentOptions& options) {
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> model,
                   models::MakeModel(fleet.preset.name, options.seed));
  double sum = 0;
  for (const RobotData* r : fleet.robots) {
    ASSIGN_OR_RETURN(double loss, ValidationLoss(model.get(), fleet.preset, *r));
    sum += loss;
  }
  return sum / static_cast<double>(fleet.robots.size());
}

}  // namespace fedec::experiment
