#include "tools/experiment/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <thread>

#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::experiment {
namespace {

constexpr auto kPollInterval = std::chrono::milliseconds(20);

int ExitCodeOf(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

StatusOr<ChildProcess> ChildProcess::Start(const std::vector<std::string>& argv,
                                           const std::string& log_path) {
  if (argv.empty()) return InvalidArgumentError("starting a child process with no program");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return InternalError(fmt::format("fork to start {} failed", argv[0]));
  if (pid == 0) {
    // A child must not outlive an experiment killed by a signal (no destructor runs then).
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    const int log = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (log >= 0) {
      dup2(log, STDOUT_FILENO);
      dup2(log, STDERR_FILENO);
    }
    execv(args[0], args.data());
    const std::string line = fmt::format("exec {} failed\n", argv[0]);
    if (write(STDERR_FILENO, line.data(), line.size()) < 0) _exit(127);
    _exit(127);
  }
  return ChildProcess(pid, log_path);
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_), log_path_(std::move(other.log_path_)) {
  other.pid_ = -1;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    Stop();
    pid_ = other.pid_;
    log_path_ = std::move(other.log_path_);
    other.pid_ = -1;
  }
  return *this;
}

ChildProcess::~ChildProcess() { Stop(); }

StatusOr<int> ChildProcess::Wait(std::chrono::milliseconds timeout) {
  if (pid_ < 0) return FailedPreconditionError("waiting for a child that was already reaped");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t done = waitpid(pid_, &status, WNOHANG);
    if (done == pid_) {
      pid_ = -1;
      return ExitCodeOf(status);
    }
    if (done < 0) {
      pid_ = -1;
      return InternalError(fmt::format("waitpid on a child (log {}) failed", log_path_));
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return DeadlineExceededError(
          fmt::format("child still running after {} ms (log {})", timeout.count(), log_path_));
    }
    std::this_thread::sleep_for(kPollInterval);
  }
}

void ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (pid_ < 0) return;
  kill(pid_, SIGTERM);
  if (Wait(grace).ok()) return;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
}

StatusOr<std::string> FindSiblingBinary(const std::string& name,
                                        const std::string& build_subdir) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return NotFoundError("cannot read /proc/self/exe to find " + name);
  for (const auto& candidate :
       {self.parent_path() / name, self.parent_path() / "../.." / build_subdir / name}) {
    if (std::filesystem::exists(candidate, error)) return candidate.lexically_normal().string();
  }
  return NotFoundError(fmt::format("no {} beside {} or in ../../{}/; give --{}-binary", name,
                                   self.string(), build_subdir,
                                   name == "fedec-server" ? "server" : "robot"));
}

std::string LogTail(const std::string& path, int max_lines) {
  StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return "";
  std::vector<std::string> lines;
  std::istringstream in(*text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string tail;
  const size_t from = lines.size() > static_cast<size_t>(max_lines) ? lines.size() - max_lines : 0;
  for (size_t i = from; i < lines.size(); ++i) tail += lines[i] + "\n";
  return tail;
}

}  // namespace fedec::experiment
