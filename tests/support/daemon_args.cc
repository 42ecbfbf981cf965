#include "tests/support/daemon_args.h"

#include "fmt/format.h"

namespace fedec::testing {
namespace {

class Argv {
 public:
  void Add(const char* flag, const std::string& value) {
    if (!value.empty()) Push(flag, value);
  }
  template <typename T>
  void Add(const char* flag, const std::optional<T>& value) {
    if (value) Push(flag, fmt::format("{}", *value));
  }
  void Flag(const char* flag, bool on) {
    if (on) args_.push_back(flag);
  }
  std::vector<std::string> Finish(const std::vector<std::string>& extra) {
    args_.insert(args_.end(), extra.begin(), extra.end());
    return std::move(args_);
  }

 private:
  void Push(const char* flag, std::string value) {
    args_.push_back(flag);
    args_.push_back(std::move(value));
  }
  std::vector<std::string> args_;
};

}  // namespace

std::vector<std::string> ServerArgv(const ServerFlags& f) {
  Argv a;
  a.Add("--listen", f.listen);
  a.Add("--state-dir", f.state_dir);
  a.Add("--keys", f.keys);
  a.Add("--model", f.model);
  a.Add("--expected-robots", f.expected_robots);
  a.Add("--min-robots", f.min_robots);
  a.Add("--round-deadline-s", f.round_deadline_s);
  a.Add("--clustering", f.clustering);
  a.Add("--eps", f.eps);
  a.Add("--min-pts", f.min_pts);
  a.Add("--embedding-dim", f.embedding_dim);
  a.Add("--handshake-timeout-s", f.handshake_timeout_s);
  a.Add("--io-timeout-s", f.io_timeout_s);
  a.Add("--metrics-listen", f.metrics_listen);  // An empty value is kept: it means "off".
  a.Add("--log-level", f.log_level);
  return a.Finish(f.extra);
}

std::vector<std::string> RobotArgv(const RobotFlags& f) {
  Argv a;
  a.Add("--id", f.id);
  a.Add("--key-file", f.key_file);
  a.Add("--server", f.server);
  a.Add("--data", f.data);
  a.Add("--state-dir", f.state_dir);
  a.Add("--model", f.model);
  a.Add("--embedder", f.embedder);
  a.Add("--local-epochs", f.local_epochs);
  a.Add("--batch", f.batch);
  a.Add("--learning-rate", f.learning_rate);
  a.Add("--init-seed", f.init_seed);
  a.Add("--val-fraction", f.val_fraction);
  a.Add("--codec", f.codec);
  a.Add("--topk-density", f.topk_density);
  a.Add("--upload-mbps", f.upload_mbps);
  a.Add("--log-level", f.log_level);
  if (!f.join) a.Add("--rounds", f.rounds);
  a.Flag("--join", f.join);
  return a.Finish(f.extra);
}

}  // namespace fedec::testing
