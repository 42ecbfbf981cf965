// ServerFlags, RobotFlags: fedec-server's and fedec-robot's command lines, spelled in one
// place for every test, bench and experiment that starts the daemons, so that a renamed
// or added flag (DESIGN.md section 3) is changed here once. A field left empty (or
// nullopt) leaves its flag out and the daemon's default applies; `extra` holds flags
// this struct does not know, appended verbatim after the others. The argv returned holds
// the flags only (callers put the binary in front when their launcher wants it).
//
// Numbers are written as fmt's "{}" writes them: the shortest text that parses back to
// the same value, so a double survives the trip through the command line exactly.
//
// Thread-safety: pure functions.
#ifndef FEDEC_TESTS_SUPPORT_DAEMON_ARGS_H_
#define FEDEC_TESTS_SUPPORT_DAEMON_ARGS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fedec::testing {

struct ServerFlags {
  std::string listen;  // --listen HOST:PORT
  std::string state_dir;
  std::string keys;  // --keys FILE (the server's key file)
  std::string model = "badgr-lite";
  std::optional<int64_t> expected_robots, min_robots, min_pts, embedding_dim;
  std::optional<double> round_deadline_s, handshake_timeout_s, io_timeout_s;
  std::optional<std::string> clustering, eps;
  std::optional<std::string> metrics_listen;  // "" turns the /metrics endpoint off.
  std::optional<std::string> log_level;
  std::vector<std::string> extra;
};

struct RobotFlags {
  std::string id;
  std::string key_file;
  std::string server;  // --server HOST:PORT
  std::string data;
  std::string state_dir;
  std::string model = "badgr-lite";
  std::optional<std::string> embedder, codec, log_level;
  std::optional<int64_t> local_epochs, batch, init_seed;
  std::optional<int64_t> rounds;  // Left out when `join`.
  std::optional<double> learning_rate, val_fraction, topk_density, upload_mbps;
  bool join = false;  // --join: a new robot sends its embedding only.
  std::vector<std::string> extra;
};

std::vector<std::string> ServerArgv(const ServerFlags& flags);
std::vector<std::string> RobotArgv(const RobotFlags& flags);

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_DAEMON_ARGS_H_
