#include "server/metrics_http.h"

#include <algorithm>

#include "common/base/log.h"
#include "fmt/format.h"

namespace fedec::server {
namespace {

using SteadyClock = std::chrono::steady_clock;

constexpr size_t kMaxDrainBytes = 64 * 1024;

std::string_view ReasonPhrase(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    default:
      return "Error";
  }
}

bool IsToken(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c > 0x20 && c < 0x7f; });
}

// Where the head ends (one past its blank line), or npos while it is incomplete.
size_t HeadEnd(std::string_view bytes) {
  size_t crlf = bytes.find("\r\n\r\n");
  size_t lf = bytes.find("\n\n");
  if (crlf != std::string_view::npos && (lf == std::string_view::npos || crlf + 2 <= lf)) {
    return crlf + 4;
  }
  return lf == std::string_view::npos ? lf : lf + 2;
}

}  // namespace

HttpReply ReplyToRequest(std::string_view head, const std::function<std::string()>& render) {
  const HttpReply bad{400, "bad request\n"};
  const size_t eol = head.find('\n');
  if (eol == std::string_view::npos) return bad;
  std::string_view line = head.substr(0, eol);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const size_t sp1 = line.find(' ');
  const size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos) return bad;
  std::string_view method = line.substr(0, sp1);
  std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  std::string_view version = line.substr(sp2 + 1);
  if (!IsToken(method) || !IsToken(target) || target.front() != '/') return bad;
  if (version.size() != 8 || version.substr(0, 7) != "HTTP/1." || version[7] < '0' ||
      version[7] > '9') {
    return bad;
  }
  if (method != "GET") return {405, "only GET is served here\n"};
  if (target.substr(0, target.find('?')) != "/metrics") return {404, "try /metrics\n"};
  return {200, render()};
}

std::string FormatHttpResponse(const HttpReply& reply) {
  const char* type = reply.status == 200 ? "text/plain; version=0.0.4; charset=utf-8"
                                         : "text/plain; charset=utf-8";
  return fmt::format(
      "HTTP/1.0 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\n"
      "Connection: close\r\n\r\n{}",
      reply.status, ReasonPhrase(reply.status), type, reply.body.size(), reply.body);
}

MetricsHttpServer::MetricsHttpServer(net::Listener listener, std::function<std::string()> render,
                                     MetricsHttpOptions options)
    : listener_(std::move(listener)), render_(std::move(render)), options_(options) {}

StatusOr<std::unique_ptr<MetricsHttpServer>> MetricsHttpServer::Start(
    const base::HostPort& address, std::function<std::string()> render,
    MetricsHttpOptions options) {
  StatusOr<net::Listener> listener = net::Listener::Bind(address, /*backlog=*/16);
  if (!listener.ok()) {
    return listener.status().WithContext(
        fmt::format("binding the metrics address {}", address.ToString()));
  }
  std::unique_ptr<MetricsHttpServer> server(
      new MetricsHttpServer(std::move(*listener), std::move(render), options));
  server->thread_ = std::thread([raw = server.get()] { raw->Loop(); });
  return server;
}

MetricsHttpServer::~MetricsHttpServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void MetricsHttpServer::Loop() {
  while (!stop_.load()) {
    StatusOr<net::Socket> socket = listener_.Accept(std::chrono::milliseconds(200));
    if (socket.ok()) {
      Serve(std::move(*socket));
    } else if (socket.status().code() == StatusCode::kResourceExhausted) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

void MetricsHttpServer::Serve(net::Socket socket) {
  const auto deadline = SteadyClock::now() + options_.request_timeout;
  std::string head;
  char buffer[1024];
  size_t end = std::string::npos;
  while (end == std::string::npos && head.size() < kMaxRequestBytes) {
    auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - SteadyClock::now());
    if (left.count() <= 0) return;  // Too slow: close without a word.
    const size_t room = std::min(sizeof(buffer), kMaxRequestBytes - head.size());
    StatusOr<size_t> n = socket.ReadSome(buffer, room, left);
    if (!n.ok() || *n == 0) return;
    head.append(buffer, *n);
    end = HeadEnd(head);
  }
  HttpReply reply = end == std::string::npos ? HttpReply{400, "request head too large\n"}
                                             : ReplyToRequest(head.substr(0, end), render_);
  if (reply.status != 200) {
    base::Logger()
        .With("peer", socket.peer())
        .Info("metrics request refused with {}", reply.status);
  }
  socket.WriteAll(FormatHttpResponse(reply), options_.request_timeout).IgnoreError();
  socket.ShutdownWrite();
  // Closing with unread request bytes would reset the connection and could destroy the
  // reply before the client reads it: drain a bounded amount first (a lingering close).
  size_t drained = 0;
  while (drained < kMaxDrainBytes) {
    StatusOr<size_t> n = socket.ReadSome(buffer, sizeof(buffer), std::chrono::milliseconds(100));
    if (!n.ok() || *n == 0) break;
    drained += *n;
  }
}

}  // namespace fedec::server
