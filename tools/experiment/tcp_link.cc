#include "tools/experiment/tcp_link.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <thread>
#include <variant>

#include "common/base/files.h"
#include "common/net/socket.h"
#include "fmt/format.h"
#include "proto_bin/handshake.h"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "proto_bin/upload.h"

namespace fedec::experiment {
namespace {

StatusOr<uint16_t> FreeLoopbackPort() {
  ASSIGN_OR_RETURN(net::Listener listener, net::Listener::Bind({"127.0.0.1", 0}));
  return listener.port();
}

class TcpLink final : public FederationLink {
 public:
  TcpLink(pid_t pid, base::HostPort server, std::map<std::string, proto::Psk> keys,
          double upload_mbps)
      : pid_(pid), server_(std::move(server)), keys_(std::move(keys)) {
    options_.send_rate_bits_per_s = upload_mbps * 1e6;
  }
  ~TcpLink() override {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }

  // Connects, retrying while the server starts (up to ~10 s).
  StatusOr<proto::ClientSession> Connect(const std::string& robot, int attempts = 1) {
    auto key = keys_.find(robot);
    if (key == keys_.end()) return NotFoundError("no key issued for robot " + robot);
    Status last;
    for (int i = 0; i < attempts; ++i) {
      StatusOr<proto::ClientSession> s =
          proto::ClientSession::Connect(server_, robot, key->second, options_);
      if (s.ok() || s.status().code() == StatusCode::kUnauthenticated) return s;
      last = s.status();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return last.WithContext("connecting to fedec-server at " + server_.ToString());
  }

  StatusOr<uint64_t> Upload(const proto::UploadBegin& begin, const std::string& blob) override {
    ASSIGN_OR_RETURN(proto::ClientSession session, Connect(begin.robot_id));
    ASSIGN_OR_RETURN(proto::UploadResult sent, proto::SendUpload(session, begin, blob));
    return sent.sent_bytes;
  }

  StatusOr<proto::ModelMsg> FetchModel(const std::string& robot, uint64_t have_round) override {
    ASSIGN_OR_RETURN(proto::ClientSession session, Connect(robot));
    RETURN_IF_ERROR(session.Send(proto::ModelRequest{have_round}));
    return ReceiveModel(session);
  }

  StatusOr<proto::ModelMsg> Join(const std::string& robot, const proto::Join& join) override {
    ASSIGN_OR_RETURN(proto::ClientSession session, Connect(robot));
    RETURN_IF_ERROR(session.Send(join));
    return ReceiveModel(session);
  }

 private:
  static StatusOr<proto::ModelMsg> ReceiveModel(proto::ClientSession& session) {
    while (true) {  // Heartbeats come while the round is still open.
      ASSIGN_OR_RETURN(proto::Message message, session.Receive());
      if (auto* model = std::get_if<proto::ModelMsg>(&message)) return std::move(*model);
      if (auto* error = std::get_if<proto::Error>(&message)) {
        return proto::ErrorCodeToStatus(error->code, "server: " + error->text);
      }
    }
  }

  pid_t pid_;
  base::HostPort server_;
  std::map<std::string, proto::Psk> keys_;
  proto::SessionOptions options_;
};

std::vector<std::string> ServerArgs(const server::ServerConfig& c, const std::string& binary,
                                    const std::string& listen, const std::string& keys) {
  return {binary,
          "--listen",
          listen,
          "--state-dir",
          c.state_dir,
          "--keys",
          keys,
          "--model",
          c.model,
          "--expected-robots",
          std::to_string(c.expected_robots),
          "--min-robots",
          std::to_string(c.min_robots),
          "--round-deadline-s",
          "600",
          "--eps",
          c.eps,
          "--min-pts",
          std::to_string(c.min_pts),
          "--embedding-dim",
          std::to_string(c.embedding_dim),
          "--log-level",
          c.log_level};
}

StatusOr<pid_t> Spawn(const std::vector<std::string>& args, const std::string& log_path) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return InternalError("fork for fedec-server failed");
  if (pid == 0) {
    FILE* log = std::fopen(log_path.c_str(), "w");
    if (log) dup2(fileno(log), STDOUT_FILENO), dup2(fileno(log), STDERR_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

StatusOr<std::string> FindServerBinary() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return NotFoundError("cannot read /proc/self/exe to find fedec-server");
  for (const auto& candidate :
       {self.parent_path() / "fedec-server", self.parent_path() / "../../server/fedec-server"}) {
    if (std::filesystem::exists(candidate, error)) return candidate.lexically_normal().string();
  }
  return NotFoundError(
      fmt::format("no fedec-server beside {} or in ../../server/; give "
                  "--server-binary",
                  self.string()));
}

StatusOr<std::unique_ptr<FederationLink>> MakeTcpLink(const server::ServerConfig& config,
                                                      const TcpLinkOptions& options) {
  std::string binary = options.server_binary;
  if (binary.empty()) {
    ASSIGN_OR_RETURN(binary, FindServerBinary());
  }
  RETURN_IF_ERROR(base::MakeDirectories(config.state_dir));
  proto::ServerKeys server_keys;
  std::map<std::string, proto::Psk> keys;
  for (const std::string& id : options.robot_ids) {
    keys[id] = proto::RandomPsk();
    server_keys.Set(id, keys[id]);
  }
  const std::string keys_path = config.state_dir + "-keys.toml";
  RETURN_IF_ERROR(server_keys.Save(keys_path));
  ASSIGN_OR_RETURN(uint16_t port, FreeLoopbackPort());
  base::HostPort server{"127.0.0.1", port};
  ASSIGN_OR_RETURN(pid_t pid, Spawn(ServerArgs(config, binary, server.ToString(), keys_path),
                                    config.state_dir + "-server.log"));
  auto link = std::make_unique<TcpLink>(pid, server, keys, options.upload_mbps);
  // Wait for the listener: a first connection (dropped) proves the server is up.
  RETURN_IF_ERROR(link->Connect(options.robot_ids.front(), 100).status());
  return std::unique_ptr<FederationLink>(std::move(link));
}

}  // namespace fedec::experiment
