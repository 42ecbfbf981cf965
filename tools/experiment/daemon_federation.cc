#include "tools/experiment/daemon_federation.h"

#include <chrono>
#include <map>
#include <optional>
#include <regex>
#include <thread>
#include <variant>

#include "common/base/stats.h"
#include "tests/support/child_process.h"
#include "common/base/files.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "robot/robot_state.h"
#include "tests/support/child_process.h"
#include "tests/support/daemon_args.h"
#include "tests/support/daemon_process.h"
#include "tests/support/logged_daemon.h"
#include "tools/experiment/subset_folder.h"

namespace fedec::experiment {
namespace {

using std::chrono::milliseconds;

// How long fedec-server gets to shut down cleanly after SIGTERM at the end.
constexpr milliseconds kServerStopGrace(10000);

// fedec-robot's largest --upload-mbps: what "unthrottled" (0) becomes.
constexpr double kUnthrottledMbps = 100000;

using testing::ChildProcess;
using testing::LogFileTail;
using testing::StartLoggedDaemon;

// `name` found as testing::FindSiblingBinary finds it in the build tree's `subdir`, or the
// flag that names it instead (--server-binary, --robot-binary: the subdir is its stem).
StatusOr<std::string> FindDaemonBinary(const std::string& name, const std::string& subdir) {
  StatusOr<std::string> found = testing::FindSiblingBinary(name, subdir);
  if (found.ok()) return found;
  return NotFoundError(fmt::format("{}; give --{}-binary", found.status().message(), subdir));
}

// What one robot daemon needs on disk.
struct RobotFiles {
  const RobotData* data = nullptr;
  std::string key_file, state_dir, data_dir, log;
  proto::Psk key{};
};

class DaemonFederation {
 public:
  DaemonFederation(const models::PresetInfo& preset, const FederatedOptions& fl,
                   const DaemonFederationOptions& options)
      : preset_(preset), fl_(fl), options_(options) {}
  ~DaemonFederation() {
    if (server_) server_->Stop(kServerStopGrace);  // At once if Finish stopped it.
  }

  Status Prepare(const std::vector<const RobotData*>& robots,
                 const std::vector<const RobotData*>& joiners) {
    server_binary_ = options_.server_binary;
    if (server_binary_.empty()) {
      ASSIGN_OR_RETURN(server_binary_, FindDaemonBinary("fedec-server", "server"));
    }
    robot_binary_ = options_.robot_binary;
    if (robot_binary_.empty()) {
      ASSIGN_OR_RETURN(robot_binary_, FindDaemonBinary("fedec-robot", "robot"));
    }
    const std::string& work = options_.work_dir;
    for (const char* sub : {"keys", "robots", "data", "logs"}) {
      RETURN_IF_ERROR(base::MakeDirectories(base::JoinPath(work, sub)));
    }
    proto::ServerKeys server_keys;
    for (const auto* list : {&robots, &joiners}) {
      for (const RobotData* r : *list) {
        const std::string& id = r->member.id;
        RobotFiles f;
        f.data = r;
        f.key = proto::RandomPsk();
        f.key_file = base::JoinPath(work, "keys/" + id + ".key");
        f.state_dir = base::JoinPath(work, "robots/" + id);
        f.data_dir = r->dataset->dir();
        f.log = base::JoinPath(work, "logs/" + id + ".log");
        if (options_.subset_data) {
          f.data_dir = base::JoinPath(work, "data/" + id);
          RETURN_IF_ERROR(WriteLeadingRowsFolder(*r, f.data_dir));
        }
        RETURN_IF_ERROR(proto::WriteRobotKeyFile(f.key_file, proto::RobotKey{id, f.key}));
        server_keys.Set(id, f.key);
        (list == &robots ? robots_ : joiners_).push_back(std::move(f));
      }
    }
    server_keys_ = base::JoinPath(work, "keys/server-keys.toml");
    return server_keys.Save(server_keys_);
  }

  Status StartServer() {
    ASSIGN_OR_RETURN(uint16_t port, testing::PickFreeLoopbackPort());
    address_ = base::HostPort{"127.0.0.1", port};
    const server::ServerConfig& c = options_.server;
    RETURN_IF_ERROR(base::MakeDirectories(c.state_dir));
    testing::ServerFlags flags;
    flags.listen = address_.ToString();
    flags.state_dir = c.state_dir;
    flags.keys = server_keys_;
    flags.model = c.model;
    flags.expected_robots = c.expected_robots;
    flags.min_robots = c.min_robots;
    flags.round_deadline_s = c.round_deadline_s;
    flags.clustering = c.clustering;
    flags.eps = c.eps;
    flags.min_pts = c.min_pts;
    flags.embedding_dim = c.embedding_dim;
    flags.metrics_listen = "";
    flags.log_level = "info";
    std::vector<std::string> args = testing::ServerArgv(flags);
    args.insert(args.begin(), server_binary_);
    const std::string log = base::JoinPath(options_.work_dir, "logs/server.log");
    ASSIGN_OR_RETURN(ChildProcess server, StartLoggedDaemon(args, log));
    server_.emplace(std::move(server));
    // The server is up once a robot's handshake succeeds (the session is dropped).
    Status last;
    for (int attempt = 0; attempt < 100; ++attempt) {
      if (!server_->running()) {
        return UnavailableError(fmt::format("fedec-server ended with {}: {}",
                                            server_->exit_status()->ToString(), LogFileTail(log)));
      }
      StatusOr<proto::ClientSession> s = Connect(robots_.front());
      if (s.ok()) return OkStatus();
      last = s.status();
      std::this_thread::sleep_for(milliseconds(100));
    }
    return last.WithContext("waiting for fedec-server at " + address_.ToString());
  }

  // Runs round `round` on every robot daemon; fills result's row of losses, bytes and
  // clusters.
  Status RunRound(int64_t round, FederatedResult* result) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<ChildProcess> children;
    for (const RobotFiles& f : robots_) {
      ASSIGN_OR_RETURN(ChildProcess child,
                       StartLoggedDaemon(RobotArgs(f, round, false), f.log));
      children.push_back(std::move(child));
    }
    const auto deadline = std::chrono::steady_clock::now() + options_.round_timeout;
    for (size_t i = 0; i < children.size(); ++i) {
      auto left = std::chrono::duration_cast<milliseconds>(deadline - std::chrono::steady_clock::now());
      RETURN_IF_ERROR(CheckExit(children[i], robots_[i], left, fmt::format("round {}", round)));
    }
    const double daemons_s = base::SecondsSince(start);
    ASSIGN_OR_RETURN(nlohmann::json status, FetchStatus());
    std::vector<double> losses;
    for (size_t i = 0; i < robots_.size(); ++i) {
      ASSIGN_OR_RETURN(tensor::ModelState model, SavedModel(robots_[i]));
      ASSIGN_OR_RETURN(double loss, Score(model, *robots_[i].data));
      losses.push_back(loss);
      RETURN_IF_ERROR(ReadRobotStatus(status, i, round, result));
    }
    result->val_loss.push_back(losses);
    if (fl_.progress) {
      double mean = 0;
      for (double x : losses) mean += x / static_cast<double>(losses.size());
      fl_.progress(fmt::format(
          "round {}/{}: average validation loss {:.5f} ({:.1f} s: {} fedec-robot daemons "
          "{:.1f} s, scoring {:.1f} s)",
          round, fl_.rounds, mean, base::SecondsSince(start), robots_.size(), daemons_s,
          base::SecondsSince(start) - daemons_s));
    }
    return OkStatus();
  }

  Status JoinAll(FederatedResult* result) {
    for (const RobotFiles& f : joiners_) {
      ASSIGN_OR_RETURN(ChildProcess child, StartLoggedDaemon(RobotArgs(f, 0, true), f.log));
      RETURN_IF_ERROR(CheckExit(child, f,
                                std::chrono::duration_cast<milliseconds>(options_.round_timeout),
                                "joining"));
      ASSIGN_OR_RETURN(int cluster, JoinedCluster(f));
      result->join_clusters.push_back(cluster);
      if (cluster == proto::kNoiseCluster) {
        result->join_models.push_back(std::nullopt);
        continue;
      }
      ASSIGN_OR_RETURN(tensor::ModelState model, SavedModel(f));
      result->join_models.push_back(std::move(model));
    }
    return OkStatus();
  }

  Status Finish(FederatedResult* result) {
    for (const RobotFiles& f : robots_) {
      ASSIGN_OR_RETURN(tensor::ModelState model, SavedModel(f));
      result->models.push_back(std::move(model));
    }
    if (server_) server_->Stop(kServerStopGrace);
    return OkStatus();
  }

  size_t robot_count() const { return robots_.size(); }

 private:
  std::vector<std::string> RobotArgs(const RobotFiles& f, int64_t rounds, bool join) const {
    testing::RobotFlags flags;
    flags.id = f.data->member.id;
    flags.key_file = f.key_file;
    flags.server = address_.ToString();
    flags.data = f.data_dir;
    flags.state_dir = f.state_dir;
    flags.model = preset_.name;
    flags.embedder = options_.embedder;
    flags.local_epochs = fl_.local_epochs;
    flags.batch = fl_.train.batch;
    flags.learning_rate = fl_.train.learning_rate;
    flags.init_seed = fl_.init_seed;
    flags.val_fraction = kRobotValFraction;
    flags.codec = fl_.codec.codec;
    flags.topk_density = fl_.codec.topk_density;
    flags.upload_mbps = options_.upload_mbps > 0 ? options_.upload_mbps : kUnthrottledMbps;
    flags.log_level = "info";
    flags.rounds = rounds;
    flags.join = join;
    std::vector<std::string> args = testing::RobotArgv(flags);
    args.insert(args.begin(), robot_binary_);
    return args;
  }

  Status CheckExit(ChildProcess& child, const RobotFiles& f, milliseconds timeout,
                   const std::string& what) {
    Status ran = child.WaitForSuccess(std::max(timeout, milliseconds(1)));
    if (ran.ok()) return OkStatus();
    return ran.WithContext(fmt::format("fedec-robot {} in {}; its log {} ends:\n{}",
                                       f.data->member.id, what, f.log, LogFileTail(f.log)));
  }

  StatusOr<proto::ClientSession> Connect(const RobotFiles& f) const {
    proto::SessionOptions session;
    return proto::ClientSession::Connect(address_, f.data->member.id, f.key, session);
  }

  StatusOr<nlohmann::json> FetchStatus() const {
    ASSIGN_OR_RETURN(proto::ClientSession session, Connect(robots_.front()));
    RETURN_IF_ERROR(session.Send(proto::StatusRequest{}));
    while (true) {
      ASSIGN_OR_RETURN(proto::Message reply, session.Receive());
      if (auto* status = std::get_if<proto::StatusReply>(&reply)) {
        nlohmann::json j = nlohmann::json::parse(status->json, nullptr, false);
        if (j.is_discarded()) return DataLossError("fedec-server sent a malformed status");
        return j;
      }
      if (auto* error = std::get_if<proto::Error>(&reply)) {
        return proto::ErrorCodeToStatus(error->code, "status: " + error->text);
      }
    }
  }

  // Robot i's cumulative bytes and cluster from the server's status after `round`.
  Status ReadRobotStatus(const nlohmann::json& status, size_t i, int64_t round,
                         FederatedResult* result) const {
    const std::string& id = robots_[i].data->member.id;
    for (const nlohmann::json& r : status.value("robots", nlohmann::json::array())) {
      if (r.value("id", "") != id) continue;
      result->upload_bytes[i] = r.value("bytes_received", uint64_t{0});
      if (round == 1) result->first_round_bytes[i] = result->upload_bytes[i];
      result->clusters[i] = r["cluster"].is_null() ? proto::kNoiseCluster : r["cluster"].get<int>();
      if (r.value("last_round", int64_t{0}) != round) {
        return InternalError(fmt::format("fedec-server has {} in round {}, not {}", id,
                                         r.value("last_round", int64_t{0}), round));
      }
      return OkStatus();
    }
    return InternalError(fmt::format("fedec-server's status has no robot {}", id));
  }

  static StatusOr<tensor::ModelState> SavedModel(const RobotFiles& f) {
    ASSIGN_OR_RETURN(robot::RobotState state, robot::LoadRobotState(f.state_dir));
    if (!state.model) return NotFoundError("no model in " + f.state_dir);
    return std::move(*state.model);
  }

  StatusOr<double> Score(const tensor::ModelState& state, const RobotData& robot) {
    if (!model_) {
      ASSIGN_OR_RETURN(model_, models::MakeModel(preset_.name, fl_.init_seed));
    }
    RETURN_IF_ERROR(model_->LoadModelState(state));
    return ValidationLoss(model_.get(), preset_, robot);
  }

  // The joiner's log line "joined: cluster N" or "joined: no cluster near, ...".
  static StatusOr<int> JoinedCluster(const RobotFiles& f) {
    ASSIGN_OR_RETURN(std::string log, base::ReadFile(f.log));
    std::smatch m;
    if (std::regex_search(log, m, std::regex("joined: cluster (\\d+)"))) return std::stoi(m[1]);
    if (log.find("joined: no cluster near") != std::string::npos) return proto::kNoiseCluster;
    return InternalError(fmt::format("no \"joined:\" line in {}", f.log));
  }

  const models::PresetInfo& preset_;
  const FederatedOptions& fl_;
  const DaemonFederationOptions& options_;
  std::string server_binary_, robot_binary_, server_keys_;
  std::vector<RobotFiles> robots_, joiners_;
  base::HostPort address_;
  std::optional<ChildProcess> server_;
  std::unique_ptr<models::Model> model_;  // For scoring.
};

}  // namespace

StatusOr<FederatedResult> RunDaemonFederation(const std::vector<const RobotData*>& robots,
                                              const std::vector<const RobotData*>& joiners,
                                              const models::PresetInfo& preset,
                                              const FederatedOptions& fl,
                                              const DaemonFederationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  FederatedResult result;
  result.upload_bytes.assign(robots.size(), 0);
  result.first_round_bytes.assign(robots.size(), 0);
  result.clusters.assign(robots.size(), proto::kNoiseCluster);
  DaemonFederation run(preset, fl, options);
  RETURN_IF_ERROR(run.Prepare(robots, joiners).WithContext("preparing the daemons' files"));
  RETURN_IF_ERROR(run.StartServer());
  for (int64_t round = 1; round <= fl.rounds; ++round) {
    RETURN_IF_ERROR(run.RunRound(round, &result));
    double mean = 0;
    for (double x : result.val_loss.back()) mean += x / static_cast<double>(robots.size());
    if (fl.stop_at_loss && mean <= *fl.stop_at_loss) break;
  }
  RETURN_IF_ERROR(run.JoinAll(&result));
  RETURN_IF_ERROR(run.Finish(&result));
  result.seconds = base::SecondsSince(start);
  return result;
}

}  // namespace fedec::experiment
