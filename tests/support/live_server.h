// LiveServer: a real fedec-server process on loopback for the reliability runner, with
// its own temporary directory, key file of `robots` robots (r000, r001, ...), the state
// directory, and the probes the pass criteria need: the status JSON (through an
// authenticated session), the process's RSS and open descriptor count from /proc.
// Built on DaemonProcess (tests/integration), so READY=1 is awaited through a fake
// NOTIFY_SOCKET exactly as systemd would, and a dying runner never leaves it behind.
//
// Thread-safety: Start/Stop/Kill from one thread; Status, RssKib and FdCount may be
// called from any thread while the process runs.
#ifndef FEDEC_TESTS_SUPPORT_LIVE_SERVER_H_
#define FEDEC_TESTS_SUPPORT_LIVE_SERVER_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/net_address.h"
#include "common/base/statusor.h"
#include "nlohmann/json.hpp"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "tests/support/daemon_process.h"

namespace fedec::testing {

struct ServerSetup {
  int robots = 4;
  int expected_robots = 1000;  // Large: the round stays open unless a test closes it.
  int min_robots = 1;
  double round_deadline_s = 600;
  double handshake_timeout_s = 1;
  double io_timeout_s = 30;
  int embedding_dim = 4;
  std::string listen_host = "127.0.0.1";  // A veth address for the netns cases (F3).
  std::vector<std::string> extra_args;  // More fedec-server flags.
};

class LiveServer {
 public:
  // Makes the directory and the key file; does not start the process.
  static StatusOr<std::unique_ptr<LiveServer>> Create(const std::string& name,
                                                      const ServerSetup& setup);
  ~LiveServer();

  // Starts fedec-server (with `env` entries added to its environment and `args` to the
  // setup's flags, for this start only) and waits for READY=1; the time from exec to
  // READY is kept in last_ready_s().
  Status Start(const std::vector<std::string>& env = {},
               const std::vector<std::string>& args = {});
  // Starts it without waiting (a crash-point run may die before READY).
  Status Launch(const std::vector<std::string>& env = {},
                const std::vector<std::string>& args = {});
  Status WaitReady();
  // SIGTERM and wait; the raw wait status.
  StatusOr<int> Stop();
  // SIGKILL and reap.
  void Kill();
  // Waits for the process to exit by itself; the raw wait status.
  StatusOr<int> WaitForExit(std::chrono::milliseconds timeout);
  bool running();

  // The key file as loaded; SaveKeys writes it back (revocation tests).
  proto::ServerKeys& keys() { return keys_; }
  Status SaveKeys();

  std::string robot(int i) const;
  const proto::Psk& key(int i) const { return robot_keys_.at(static_cast<size_t>(i)); }
  base::HostPort address() const { return {setup_.listen_host, port_}; }
  uint16_t port() const { return port_; }
  const std::string& dir() const { return dir_; }
  std::string state_dir() const { return dir_ + "/state"; }
  double last_ready_s() const { return last_ready_s_; }
  pid_t pid() const;
  std::string LogTail(size_t bytes = 3000) const;
  // Every notify message received so far (READY=1, STATUS=, WATCHDOG=1, ...), after
  // waiting up to `wait` for more while the process runs (E3).
  const std::vector<std::string>& Notifications(std::chrono::milliseconds wait);

  // A session as robot i (unthrottled unless options say otherwise).
  StatusOr<proto::ClientSession> Connect(int i, proto::SessionOptions options = {}) const;
  // The server's status JSON, asked as robot 0.
  StatusOr<nlohmann::json> StatusJson() const;
  // VmRSS in KiB and the number of open descriptors; -1 when the process is gone.
  int64_t RssKib() const;
  int FdCount() const;

 private:
  LiveServer() = default;
  std::vector<std::string> Args(const std::vector<std::string>& more) const;

  ServerSetup setup_;
  std::string dir_;
  uint16_t port_ = 0;
  proto::ServerKeys keys_;
  std::vector<proto::Psk> robot_keys_;
  std::optional<testing::DaemonProcess> process_;
  double last_ready_s_ = 0;
  std::chrono::steady_clock::time_point launched_;
};

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_LIVE_SERVER_H_
