// ServerDaemon: fedec-server's process: the state store, the key file, the Federation,
// the listening socket and the threads around them, a fixed number whatever the fleet:
//   - the event loop (Run, on the caller's thread; event_loop.h): every connection on
//     one epoll loop, with worker_threads workers for handshakes, decoding, validation
//     and the uploads' group-committed steps; it pings the watchdog;
//   - the round thread: closes and aggregates rounds when they are due (aggregation on
//     aggregation_threads threads, fed_ec_round.h), then tells the loop;
//   - the metrics thread (metrics_listen set): answers GET /metrics (metrics_http.h). An
//     address that cannot be bound is logged and the daemon serves without metrics: the
//     observer must not stop the fleet.
// The watchdog is pinged by the event loop only (ServiceNotifier::max_block bounds its
// waits), so that a wedged loop stops the pings; the round thread is not watched (an
// aggregation may legitimately take longer than the watchdog's interval). Test seams,
// both config keys documented as test-only: with test_wedge_file = PATH the event loop
// stops (no accepts, no pings, a STATUS= line first) while that file exists
// (tests/reliability, E3); test_crash_point = POINT:N becomes the state store's crash hook
// (crash_point.h, C2). Empty, they do nothing.
// Shutdown (SIGTERM) stops accepting, lets the workers finish what they hold, closes the
// sockets, joins every thread and returns; everything acknowledged is already on disk.
//
// Thread-safety: Start and Run from one thread; the other threads are internal.
#ifndef FEDEC_SERVER_SERVER_DAEMON_H_
#define FEDEC_SERVER_SERVER_DAEMON_H_

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "common/base/clock.h"
#include "common/base/service_notifier.h"
#include "common/net/socket.h"
#include "proto_bin/key_files.h"
#include "server/event_loop.h"
#include "server/federation.h"
#include "server/metrics.h"
#include "server/metrics_http.h"
#include "server/server_config.h"
#include "server/state_store.h"

namespace fedec::server {

class ServerDaemon {
 public:
  // Opens the state (running recovery), loads the keys and binds the listening socket.
  static StatusOr<std::unique_ptr<ServerDaemon>> Start(const ServerConfig& config,
                                                       base::Clock* clock);
  ~ServerDaemon();

  uint16_t port() const { return listener_.port(); }
  // The metrics endpoint's port; 0 when it is off.
  uint16_t metrics_port() const { return metrics_http_ ? metrics_http_->port() : 0; }
  // Serves until base::ShutdownRequested() or a fatal error; OK on a clean stop.
  Status Run(base::ServiceNotifier* notifier);

 private:
  ServerDaemon(ServerConfig config, base::Clock* clock);
  Status StartLoop();
  // Logs what malloc and SQLite hold after a round (the soak's RSS figure explained).
  // Logs the allocator's and SQLite's account after `closed_round` closed and the arenas
  // were trimmed (tests/reliability's soak samples RSS once this line is out).
  void LogMemory(int64_t closed_round);
  void RoundLoop();
  void StartMetrics();
  // Raises the soft descriptor limit to what max_connections needs (up to the hard
  // limit) and notes the descriptors open before the first connection (connection_cap.h).
  void BudgetDescriptors();
  // Upload files open at once at most: one per worker (group commit), one per
  // aggregation thread.
  int FileSlots() const;
  void Fail(const Status& status);

  ServerConfig config_;
  base::Clock* clock_;
  base::Logger log_;
  ServerMetrics metrics_;  // Before everything that counts into it.
  std::unique_ptr<StateStore> store_;
  std::unique_ptr<Federation> federation_;
  proto::ServerKeys keys_;
  net::Listener listener_;
  std::unique_ptr<MetricsHttpServer> metrics_http_;
  std::thread round_thread_;
  std::atomic<bool> stop_{false};
  proto::KeyLookup key_lookup_;
  std::unique_ptr<ConnectionLoop> loop_;  // Before round_thread_ uses it; after the rest.
  int descriptors_at_start_ = 0;
  std::mutex fatal_mu_;
  Status fatal_;
};

// The Federation options a server configuration implies (layout from the preset).
StatusOr<FederationOptions> FederationOptionsFor(const ServerConfig& config);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_SERVER_DAEMON_H_
