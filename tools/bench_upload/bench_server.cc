#include "tools/bench_upload/bench_server.h"

#include <sched.h>
#include <stdlib.h>

#include <filesystem>
#include <future>

#include "common/base/service_notifier.h"
#include "common/base/shutdown.h"
#include "fmt/format.h"
#include "proto_bin/handshake.h"
#include "server/server_daemon.h"

namespace fedec::bench_upload {

StatusOr<std::unique_ptr<BenchServer>> BenchServer::Start(const BenchServerOptions& options) {
  std::unique_ptr<BenchServer> s(new BenchServer());
  char dir[] = "/tmp/fedec_bench_upload_XXXXXX";
  if (mkdtemp(dir) == nullptr) return ErrnoToStatus(errno, "making a temporary directory");
  s->dir_ = dir;
  s->host_ = options.listen_host;
  // The keys as `fedec keygen --robot R --server-keys FILE --out FILE` makes them.
  proto::ServerKeys keys;
  for (const std::string& robot : options.robots) {
    const std::string path = s->dir_ + "/" + robot + ".key";
    const proto::Psk psk = proto::RandomPsk();
    keys.Set(robot, psk);
    RETURN_IF_ERROR(proto::WriteRobotKeyFile(path, {robot, psk}));
    ASSIGN_OR_RETURN(proto::RobotKey read, proto::ReadRobotKeyFile(path));
    s->robot_keys_[robot] = read.key;
  }
  server::ServerConfig config = options.config;
  config.keys = s->dir_ + "/server-keys.toml";
  config.state_dir = s->dir_ + "/state";
  config.listen = options.listen_host + ":0";
  RETURN_IF_ERROR(keys.Save(config.keys));
  RETURN_IF_ERROR(server::ValidateServerConfig(config));

  std::promise<StatusOr<uint16_t>> port;
  std::future<StatusOr<uint16_t>> port_ready = port.get_future();
  const int netns_fd = options.netns_fd;
  BenchServer* self = s.get();
  s->thread_ = std::thread([self, config, netns_fd, &port] {
    // The listening socket is made on this thread, so it lives in the namespace.
    if (netns_fd >= 0 && setns(netns_fd, CLONE_NEWNET) != 0) {
      return port.set_value(ErrnoToStatus(errno, "setns into the benchmark namespace"));
    }
    StatusOr<std::unique_ptr<server::ServerDaemon>> daemon =
        server::ServerDaemon::Start(config, base::Clock::Real());
    if (!daemon.ok()) return port.set_value(daemon.status());
    port.set_value((*daemon)->port());
    base::ServiceNotifier notifier(base::Clock::Real());
    self->run_status_ = (*daemon)->Run(&notifier);
  });
  StatusOr<uint16_t> p = port_ready.get();
  if (!p.ok()) {
    s->thread_.join();
    return p.status().WithContext("starting the benchmark's fedec-server");
  }
  s->port_ = *p;
  return s;
}

BenchServer::~BenchServer() {
  base::RequestShutdown();
  if (thread_.joinable()) thread_.join();
  std::error_code ignored;
  std::filesystem::remove_all(dir_, ignored);
}

StatusOr<proto::ClientSession> BenchServer::Connect(const std::string& robot,
                                                    double rate_bits_per_s) const {
  auto key = robot_keys_.find(robot);
  if (key == robot_keys_.end()) {
    return NotFoundError(fmt::format("benchmark robot {} has no key", robot));
  }
  proto::SessionOptions options;
  options.send_rate_bits_per_s = rate_bits_per_s;
  return proto::ClientSession::Connect(address(), robot, key->second, options);
}

}  // namespace fedec::bench_upload
