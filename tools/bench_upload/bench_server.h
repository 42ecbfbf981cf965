// BenchServer: a real fedec-server (server::ServerDaemon: the state store, the Federation,
// the connection handler) running on a thread of this process, for benchmarks that must
// measure the real server code path. Its keys are made as `fedec keygen` makes them (a
// fresh libsodium key per robot, the server key file and one robot key file each, mode
// 0600, read back as the robot reads its file); its state lives in a temporary directory
// removed on destruction.
//
// The daemon serves until base::ShutdownRequested(), which is process-wide: destroying a
// BenchServer requests shutdown, so every BenchServer of the process stops then. Create
// all of them first, destroy them together at the end.
//
// Thread-safety: Connect may be called from any thread; the rest from the owner's.
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_BENCH_SERVER_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_BENCH_SERVER_H_

#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/base/net_address.h"
#include "common/base/statusor.h"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "server/server_config.h"

namespace fedec::bench_upload {

struct BenchServerOptions {
  server::ServerConfig config;            // listen, state_dir and keys are filled in by Start.
  std::string listen_host = "127.0.0.1";  // Port 0: a free one.
  std::vector<std::string> robots;        // Robot ids to make keys for.
  int netns_fd = -1;                      // When >= 0, the daemon runs in this network namespace.
};

class BenchServer {
 public:
  static StatusOr<std::unique_ptr<BenchServer>> Start(const BenchServerOptions& options);
  ~BenchServer();

  base::HostPort address() const { return {host_, port_}; }
  // An authenticated session as `robot`, its uplink paced at rate_bits_per_s (0 = none).
  StatusOr<proto::ClientSession> Connect(const std::string& robot, double rate_bits_per_s) const;

 private:
  BenchServer() = default;

  std::string dir_;
  std::string host_;
  uint16_t port_ = 0;
  std::map<std::string, proto::Psk> robot_keys_;
  std::thread thread_;
  Status run_status_;
};

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_BENCH_SERVER_H_
