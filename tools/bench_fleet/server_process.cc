#include "tools/bench_fleet/server_process.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "common/base/files.h"
#include "common/net/socket.h"
#include "fmt/format.h"

namespace fedec::bench {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

// The number after `key:` in /proc/PID/status, in kB; 0 when absent.
int64_t StatusField(const std::string& status, std::string_view key) {
  size_t at = status.find(fmt::format("\n{}:", key));
  if (at == std::string::npos) return 0;
  return std::strtoll(status.c_str() + at + key.size() + 2, nullptr, 10);
}

StatusOr<std::string> HttpGetBody(uint16_t port, std::string_view path) {
  ASSIGN_OR_RETURN(net::Socket socket,
                   net::Socket::Connect({"127.0.0.1", port}, milliseconds(2000)));
  RETURN_IF_ERROR(
      socket.WriteAll(fmt::format("GET {} HTTP/1.0\r\n\r\n", path), milliseconds(2000)));
  std::string reply;
  char buffer[16384];
  while (true) {
    ASSIGN_OR_RETURN(size_t n, socket.ReadSome(buffer, sizeof(buffer), milliseconds(10000)));
    if (n == 0) break;
    reply.append(buffer, n);
  }
  if (reply.rfind("HTTP/1.0 200", 0) != 0) {
    return UnavailableError(
        fmt::format("GET {} on port {}: {}", path, port, reply.substr(0, reply.find('\r'))));
  }
  size_t body = reply.find("\r\n\r\n");
  return body == std::string::npos ? std::string() : reply.substr(body + 4);
}

}  // namespace

StatusOr<ProcessSample> SampleProcess(pid_t pid) {
  const std::string dir = fmt::format("/proc/{}", pid);
  ASSIGN_OR_RETURN(std::string status, base::ReadFile(dir + "/status"));
  ASSIGN_OR_RETURN(std::string stat, base::ReadFile(dir + "/stat"));
  ProcessSample s;
  s.rss_mb = static_cast<double>(StatusField(status, "VmRSS")) / 1024.0;
  s.peak_rss_mb = static_cast<double>(StatusField(status, "VmHWM")) / 1024.0;
  s.threads = StatusField(status, "Threads");
  // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
  size_t close = stat.rfind(')');
  if (close == std::string::npos) return DataLossError(dir + "/stat: no command name");
  std::vector<std::string> fields;
  for (size_t p = close + 2; p < stat.size();) {
    size_t e = stat.find(' ', p);
    fields.push_back(stat.substr(p, e == std::string::npos ? std::string::npos : e - p));
    if (e == std::string::npos) break;
    p = e + 1;
  }
  if (fields.size() < 13) return DataLossError(dir + "/stat: too few fields");
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  s.cpu_s =
      (std::strtod(fields[11].c_str(), nullptr) + std::strtod(fields[12].c_str(), nullptr)) / ticks;
  DIR* fds = ::opendir((dir + "/fd").c_str());
  if (fds == nullptr) return ErrnoToStatus(errno, "opendir " + dir + "/fd");
  while (dirent* e = ::readdir(fds)) s.open_fds += e->d_name[0] != '.';
  ::closedir(fds);
  return s;
}

StatusOr<ServerProcess> ServerProcess::Start(const std::string& binary,
                                             const std::vector<std::string>& args,
                                             const std::string& log_path, uint16_t metrics_port,
                                             std::chrono::milliseconds timeout) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) return ErrnoToStatus(errno, "opening " + log_path);
  pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    return ErrnoToStatus(errno, "fork");
  }
  if (pid == 0) {
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execv(binary.c_str(), argv.data());
    std::fprintf(stderr, "execv %s: %s\n", binary.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(log_fd);
  ServerProcess server(pid, metrics_port);
  const auto deadline = SteadyClock::now() + timeout;
  while (true) {
    int wstatus = 0;
    if (::waitpid(pid, &wstatus, WNOHANG) == pid) {
      server.pid_ = -1;
      return FailedPreconditionError(fmt::format("{} exited with status {} before serving; see {}",
                                                 binary, wstatus, log_path));
    }
    if (server.Scrape().ok()) return server;
    if (SteadyClock::now() > deadline) {
      return DeadlineExceededError(fmt::format("{} did not serve /metrics on port {} within {} ms",
                                               binary, metrics_port, timeout.count()));
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
}

ServerProcess::ServerProcess(ServerProcess&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)), metrics_port_(other.metrics_port_) {}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
}

StatusOr<std::string> ServerProcess::Scrape() const {
  return HttpGetBody(metrics_port_, "/metrics");
}

StatusOr<int> ServerProcess::Stop(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return FailedPreconditionError("the server is not running");
  ::kill(pid_, SIGTERM);
  const auto deadline = SteadyClock::now() + timeout;
  while (SteadyClock::now() < deadline) {
    int wstatus = 0;
    if (::waitpid(pid_, &wstatus, WNOHANG) == pid_) {
      pid_ = -1;
      return wstatus;
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  return DeadlineExceededError(
      fmt::format("server {} did not stop within {} ms", pid_, timeout.count()));
}

std::optional<double> MetricValue(std::string_view text, std::string_view name) {
  const std::string needle = fmt::format("\n{} ", name);
  const std::string padded = fmt::format("\n{}", text);
  size_t at = padded.find(needle);
  if (at == std::string::npos) return std::nullopt;
  return std::strtod(padded.c_str() + at + needle.size(), nullptr);
}

StatusOr<uint16_t> FreeLoopbackPort() {
  ASSIGN_OR_RETURN(net::Listener l, net::Listener::Bind({"127.0.0.1", 0}));
  return l.port();
}

}  // namespace fedec::bench
