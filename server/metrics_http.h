// MetricsHttpServer: a minimal HTTP/1.0 responder that serves ServerMetrics::Render() at
// GET /metrics on its own address and thread, for a Prometheus scraper. No HTTP library:
// one request per connection, answered and closed.
//
// Safe against bad clients: the request head is read into a buffer of at most
// kMaxRequestBytes within `request_timeout` (a total deadline, not per read), so a silent
// or endless client costs one bounded wait; anything that is not a well-formed
// `GET /metrics HTTP/1.x` gets 400, 404 or 405 and the connection is closed. Connections
// are served one at a time (a scraper makes one request per interval); a slow client
// delays the next by at most the timeout.
//
// Thread-safety: Start and the destructor from one thread; `render` is called on the
// metrics thread and must be thread-safe.
#ifndef FEDEC_SERVER_METRICS_HTTP_H_
#define FEDEC_SERVER_METRICS_HTTP_H_

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include "common/base/net_address.h"
#include "common/base/statusor.h"
#include "common/net/socket.h"

namespace fedec::server {

inline constexpr size_t kMaxRequestBytes = 8192;

struct HttpReply {
  int status = 200;
  std::string body;
};

// The reply to a complete request head (request line and headers, up to the blank
// line): 200 and `render()` for GET /metrics (a query string is ignored), 405 for another
// method, 404 for another path, 400 for anything malformed.
HttpReply ReplyToRequest(std::string_view head, const std::function<std::string()>& render);

// The bytes of `reply` as an HTTP/1.0 response with Content-Length, closing.
std::string FormatHttpResponse(const HttpReply& reply);

struct MetricsHttpOptions {
  std::chrono::milliseconds request_timeout{2000};
};

class MetricsHttpServer {
 public:
  // Binds `address` (port 0 picks one) and starts the metrics thread.
  static StatusOr<std::unique_ptr<MetricsHttpServer>> Start(const base::HostPort& address,
                                                            std::function<std::string()> render,
                                                            MetricsHttpOptions options = {});
  // Stops the thread (within ~200 ms plus one request timeout) and closes the listener.
  ~MetricsHttpServer();

  uint16_t port() const { return listener_.port(); }

 private:
  MetricsHttpServer(net::Listener listener, std::function<std::string()> render,
                    MetricsHttpOptions options);
  void Loop();
  void Serve(net::Socket socket);

  net::Listener listener_;
  std::function<std::string()> render_;
  MetricsHttpOptions options_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_METRICS_HTTP_H_
