#include "tests/support/live_server.h"

#include <signal.h>

#include <cmath>

#include "common/base/descriptors.h"
#include "tests/support/process_sample.h"
#include "fmt/format.h"
#include "tests/support/daemon_args.h"

namespace fedec::testing {
namespace {

using std::chrono::milliseconds;
const std::string kServerBinary = std::string(FEDEC_BINARY_DIR) + "/server/fedec-server";

}  // namespace

StatusOr<std::unique_ptr<LiveServer>> LiveServer::Create(const std::string& name,
                                                         const ServerSetup& setup) {
  std::unique_ptr<LiveServer> s(new LiveServer());
  s->setup_ = setup;
  ASSIGN_OR_RETURN(s->dir_, testing::MakeTempDir("fedec_rel_" + name));
  ASSIGN_OR_RETURN(s->port_, testing::PickFreeLoopbackPort());
  for (int i = 0; i < setup.robots; ++i) {
    s->robot_keys_.push_back(proto::RandomPsk());
    s->keys_.Set(s->robot(i), s->robot_keys_.back());
  }
  RETURN_IF_ERROR(s->SaveKeys());
  return s;
}

LiveServer::~LiveServer() {
  process_.reset();  // SIGKILLs a process still running.
  if (!dir_.empty()) testing::RemoveTree(dir_);
}

Status LiveServer::SaveKeys() { return keys_.Save(dir_ + "/keys.toml"); }

std::string LiveServer::robot(int i) const { return fmt::format("r{:03d}", i); }

std::vector<std::string> LiveServer::Args(const std::vector<std::string>& more) const {
  ServerFlags f;
  f.listen = fmt::format("{}:{}", setup_.listen_host, port_);
  f.state_dir = state_dir();
  f.keys = dir_ + "/keys.toml";
  f.expected_robots = setup_.expected_robots;
  f.min_robots = setup_.min_robots;
  f.round_deadline_s = setup_.round_deadline_s;
  f.embedding_dim = setup_.embedding_dim;
  f.handshake_timeout_s = setup_.handshake_timeout_s;
  f.io_timeout_s = setup_.io_timeout_s;
  f.extra = setup_.extra_args;
  f.extra.insert(f.extra.end(), more.begin(), more.end());
  return ServerArgv(f);
}

Status LiveServer::Launch(const std::vector<std::string>& env,
                          const std::vector<std::string>& args) {
  process_.reset();
  launched_ = std::chrono::steady_clock::now();
  ASSIGN_OR_RETURN(testing::DaemonProcess p,
                   testing::DaemonProcess::Start("server", kServerBinary, Args(args), dir_, env));
  process_.emplace(std::move(p));
  return OkStatus();
}

Status LiveServer::WaitReady() {
  if (!process_) return FailedPreconditionError("server not launched");
  RETURN_IF_ERROR(process_->WaitForNotify("READY=1", milliseconds(30000)).status());
  last_ready_s_ =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - launched_).count();
  return OkStatus();
}

Status LiveServer::Start(const std::vector<std::string>& env,
                         const std::vector<std::string>& args) {
  RETURN_IF_ERROR(Launch(env, args));
  return WaitReady();
}

StatusOr<int> LiveServer::Stop() {
  if (!process_) return FailedPreconditionError("server not launched");
  process_->Signal(SIGTERM);
  return process_->WaitForExit(milliseconds(20000));
}

void LiveServer::Kill() {
  if (!process_ || !process_->running()) return;
  process_->Signal(SIGKILL);
  (void)process_->WaitForExit(milliseconds(10000));
}

StatusOr<int> LiveServer::WaitForExit(std::chrono::milliseconds timeout) {
  if (!process_) return FailedPreconditionError("server not launched");
  return process_->WaitForExit(timeout);
}

bool LiveServer::running() { return process_ && process_->running(); }

pid_t LiveServer::pid() const { return process_ ? process_->pid() : -1; }

std::string LiveServer::LogTail(size_t bytes) const {
  return process_ ? process_->LogTail(bytes) : "";
}

const std::vector<std::string>& LiveServer::Notifications(std::chrono::milliseconds wait) {
  static const std::vector<std::string> kNone;
  if (!process_) return kNone;
  // DaemonProcess drains its notify socket while it waits; a running process only times out.
  if (process_->running()) (void)process_->WaitForExit(wait);
  return process_->notifications();
}

StatusOr<proto::ClientSession> LiveServer::Connect(int i, proto::SessionOptions options) const {
  options.connect_timeout = milliseconds(3000);
  return proto::ClientSession::Connect(address(), robot(i), key(i), options);
}

StatusOr<nlohmann::json> LiveServer::StatusJson() const {
  ASSIGN_OR_RETURN(proto::ClientSession session, Connect(0));
  RETURN_IF_ERROR(session.Send(proto::StatusRequest{}));
  ASSIGN_OR_RETURN(proto::Message reply, session.Receive());
  auto* status = std::get_if<proto::StatusReply>(&reply);
  if (status == nullptr) return InternalError("status: the server sent no STATUS_REPLY");
  return nlohmann::json::parse(status->json);
}

int64_t LiveServer::RssKib() const {
  StatusOr<testing::ProcessSample> sample = testing::SampleProcess(pid());
  return sample.ok() ? std::llround(sample->rss_mb * 1024) : -1;
}

int LiveServer::FdCount() const {
  StatusOr<int> fds = base::OpenDescriptorCount(pid());
  return fds.ok() ? *fds : -1;
}

}  // namespace fedec::testing
