// ResultToJson (report.h).
#include <map>
#include <set>

#include "tools/experiment/report.h"

namespace fedec::experiment {
namespace {

using nlohmann::json;

json Nullable(const std::optional<int>& v) { return v ? json(*v) : json(nullptr); }

uint64_t PerRobotPerRound(const std::vector<uint64_t>& bytes, size_t rounds) {
  uint64_t sum = 0;
  for (uint64_t b : bytes) sum += b;
  return bytes.empty() || rounds == 0 ? 0 : sum / (bytes.size() * rounds);
}

json ModeJson(const ExperimentResult& r, const ModeOutcome& m, const double* ipr) {
  json per_robot = json::array();
  for (size_t i = 0; i < r.robots.size(); ++i) {
    json robot = {{"id", r.robots[i].id},
                  {"environment", r.robots[i].environment},
                  {"val_loss", m.final_loss()[i]},
                  {"upload_bytes", m.upload_bytes[i]}};
    if (!m.download_bytes.empty()) robot["download_bytes"] = m.download_bytes[i];
    if (ipr) {
      robot["cluster"] = m.clusters[i] < 0 ? json(nullptr) : json(m.clusters[i]);
      robot["beats_local"] = m.final_loss()[i] < r.local.final_loss()[i];
    }
    per_robot.push_back(robot);
  }
  json j = {{"avg_val_loss", m.AverageFinalLoss()},
            {"local_epochs", m.epochs_per_round},
            {"epochs_total", m.epochs_total},
            {"seconds", m.seconds},
            {"avg_val_loss_by_round", m.AverageByRound()},
            {"per_robot", per_robot}};
  if (ipr) {
    j["ipr"] = *ipr;
    const size_t rounds = m.val_loss.size();
    j["upload_bytes_per_robot_per_round"] = PerRobotPerRound(m.upload_bytes, rounds);
    j["download_bytes_per_robot_per_round"] = PerRobotPerRound(m.download_bytes, rounds);
    j["avg_val_loss_by_round_per_robot"] = m.val_loss;
  }
  return j;
}

}  // namespace

json EpsRulesJson(const ExperimentResult& r) {
  json rules = json::array();
  for (const EpsRuleOutcome& e : r.eps_rules) {
    rules.push_back({{"rule", e.rule},
                     {"eps", e.eps},
                     {"ari", e.ari},
                     {"clusters", e.clusters},
                     {"noise_robots", e.noise_robots}});
  }
  return rules;
}

namespace {

json ClusteringJson(const ExperimentResult& r) {
  std::map<int, std::vector<size_t>> members;
  json noise = json::array();
  for (size_t i = 0; i < r.robots.size(); ++i) {
    if (r.fedec.clusters[i] < 0) {
      noise.push_back(r.robots[i].id);
    } else {
      members[r.fedec.clusters[i]].push_back(i);
    }
  }
  json clusters = json::array();
  for (const auto& [k, robots] : members) {
    json ids = json::array();
    std::set<std::string> envs;
    for (size_t i : robots) ids.push_back(r.robots[i].id), envs.insert(r.robots[i].environment);
    clusters.push_back({{"cluster", k}, {"robots", ids}, {"environments", envs}});
  }
  json pca_robots = json::array(), pca_joiners = json::array();
  for (size_t i = 0; i < r.robot_projection.size(); ++i) {
    pca_robots.push_back(
        {{"id", r.robots[i].id}, {"x", r.robot_projection[i][0]}, {"y", r.robot_projection[i][1]}});
  }
  for (size_t j = 0; j < r.joiner_projection.size(); ++j) {
    pca_joiners.push_back({{"id", r.joiners[j].id},
                           {"x", r.joiner_projection[j][0]},
                           {"y", r.joiner_projection[j][1]}});
  }
  return {{"ari", r.ari},
          {"clusters", clusters},
          {"noise", noise},
          {"pca",
           {{"explained_variance_ratio", r.explained_variance},
            {"robots", pca_robots},
            {"joiners", pca_joiners}}}};
}

json SweepJson(const ExperimentResult& r) {
  json points = json::array();
  for (const SweepPoint& p : r.sweep) {
    points.push_back({{"local_epochs", p.local_epochs},
                      {"rounds_to_target", Nullable(p.rounds_to_target)},
                      {"avg_val_loss_by_round", p.average_by_round},
                      {"seconds", p.seconds}});
  }
  const int rounds = r.options.sweep_rounds > 0 ? r.options.sweep_rounds : r.options.rounds;
  return {{"target_loss", r.target_loss},
          {"target_rule", r.target_rule},
          {"rounds", rounds},
          {"points", points}};
}

json CodecsJson(const ExperimentResult& r) {
  json codecs = json::array();
  for (const CodecOutcome& c : r.codecs) {
    codecs.push_back({{"codec", c.codec},
                      {"final_avg_val_loss", c.final_average_loss},
                      {"first_round_bytes_per_robot", c.first_round_bytes_per_robot},
                      {"bytes_per_robot_per_round", c.bytes_per_robot_per_round},
                      {"upload_bytes_per_robot", c.upload_bytes},
                      {"avg_val_loss_by_round", c.average_by_round},
                      {"seconds", c.seconds}});
  }
  return codecs;
}

json TransferJson(const ExperimentResult& r) {
  json transfer = json::array();
  for (const TransferOutcome& t : r.transfer) {
    transfer.push_back({{"id", t.id},
                        {"environment", t.environment},
                        {"cluster", t.cluster < 0 ? json(nullptr) : json(t.cluster)},
                        {"cluster_model_loss", t.cluster_model_loss},
                        {"fedavg_model_loss", t.fedavg_model_loss},
                        {"local_only_loss", t.local_only_loss},
                        {"initial_model_loss", t.initial_model_loss},
                        {"join", {{"nearest_robot_distance", t.nearest_distance},
                                  {"nearest_core_distance", t.nearest_core_distance},
                                  {"eps", t.eps},
                                  {"join_radius", t.join_radius},
                                  {"within_eps", t.within_eps}}}});
  }
  return transfer;
}

}  // namespace

json ResultToJson(const ExperimentResult& r) {
  const ExperimentOptions& o = r.options;
  json j = {{"budget", o.budget},
            {"fleet_seed", r.fleet_seed ? json(*r.fleet_seed) : json(nullptr)},
            {"init_seed", o.seed},
            {"eps", o.eps},
            {"embedder", o.embedder},
            {"untrained_avg_val_loss", r.untrained_loss},
            {"score_loss_weights", r.score_loss_weights},
            {"model", r.preset},
            {"params", r.parameters},
            {"data", o.data_dir},
            {"transport", o.transport},
            {"rounds", o.rounds},
            {"local_epochs", o.local_epochs},
            {"codec", o.codec},
            {"seed", o.seed},
            {"batch", o.train.batch},
            {"learning_rate", o.train.learning_rate},
            {"data_fraction", o.data_fraction},
            {"seconds", r.seconds},
            {"environments", r.environments}};
  j["epoch_budget"] = {{"local", r.local.epochs_total},
                       {"central", r.central.epochs_total},
                       {"fedavg", r.fedavg.epochs_total},
                       {"fedec", r.fedec.epochs_total}};
  j["modes"] = {{"local", ModeJson(r, r.local, nullptr)},
                {"central", ModeJson(r, r.central, nullptr)},
                {"fedavg", ModeJson(r, r.fedavg, &r.fedavg_ipr)},
                {"fedec", ModeJson(r, r.fedec, &r.fedec_ipr)}};
  for (size_t k = 0; k < r.extra.size(); ++k) {
    j["modes"][r.extra[k].name] = ModeJson(r, r.extra[k], &r.extra_ipr[k]);
    j["epoch_budget"][r.extra[k].name] = r.extra[k].epochs_total;
  }
  j["clustering"] = ClusteringJson(r);
  j["clustering"]["eps_rules"] = EpsRulesJson(r);
  j["transfer"] = TransferJson(r);
  j["epochs_sweep"] = SweepJson(r);
  j["codecs"] = CodecsJson(r);
  json bytes = json::object();
  for (size_t i = 0; i < r.robots.size(); ++i) {
    bytes[r.robots[i].id] = {{"local", 0},
                             {"central", r.central.upload_bytes[i]},
                             {"fedavg", r.fedavg.upload_bytes[i]},
                             {"fedec", r.fedec.upload_bytes[i]}};
  }
  j["upload_bytes"] = bytes;
  json models = json::object();
  for (const auto& [mode, robot, path] : r.model_files) models[mode][robot] = path;
  j["models"] = models;
  return j;
}

}  // namespace fedec::experiment
