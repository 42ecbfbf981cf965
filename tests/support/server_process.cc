#include "tests/support/server_process.h"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>

#include "common/base/files.h"
#include "common/net/socket.h"
#include "fmt/format.h"

namespace fedec::testing {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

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

StatusOr<ServerProcess> ServerProcess::Start(const std::string& binary,
                                             const std::vector<std::string>& args,
                                             const std::string& log_path, uint16_t metrics_port,
                                             std::chrono::milliseconds timeout) {
  testing::ChildOptions options;
  options.argv = {binary};
  options.argv.insert(options.argv.end(), args.begin(), args.end());
  options.stdout_to = testing::ChildOutput::AppendToFile(log_path);
  options.stderr_to = testing::ChildOutput::LikeStdout();
  ASSIGN_OR_RETURN(testing::ChildProcess child, testing::ChildProcess::Start(std::move(options)));
  ServerProcess server(std::move(child), metrics_port);
  const auto deadline = SteadyClock::now() + timeout;
  while (!server.Scrape().ok()) {
    if (StatusOr<testing::ExitStatus> ended = server.child_.Wait(milliseconds(50)); ended.ok()) {
      return FailedPreconditionError(fmt::format("{} ended with {} before serving; see {}", binary,
                                                 ended->ToString(), log_path));
    }
    if (SteadyClock::now() > deadline) {
      return DeadlineExceededError(fmt::format("{} did not serve /metrics on port {} within {} ms",
                                               binary, metrics_port, timeout.count()));
    }
  }
  return server;
}

StatusOr<std::string> ServerProcess::Scrape() const {
  return HttpGetBody(metrics_port_, "/metrics");
}

Status ServerProcess::Stop(std::chrono::milliseconds timeout) {
  RETURN_IF_ERROR(child_.Signal(SIGTERM));
  return child_.WaitForSuccess(timeout);
}

std::optional<double> MetricValue(std::string_view text, std::string_view name) {
  const std::string needle = fmt::format("\n{} ", name);
  const std::string padded = fmt::format("\n{}", text);
  size_t at = padded.find(needle);
  if (at == std::string::npos) return std::nullopt;
  return std::strtod(padded.c_str() + at + needle.size(), nullptr);
}

}  // namespace fedec::testing
