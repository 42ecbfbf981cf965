// FaultProxy: a TCP proxy on loopback that injects network faults at chosen byte offsets
// (RELIABILITY.md C6, F4, F5), in the manner of toxiproxy's reset_peer / limit_data /
// timeout toxics. Each accepted connection takes the next queued FaultPlan (none when the
// queue is empty) and is relayed to the upstream server by its own thread:
//   reset_after_up      after that many robot->server bytes, both sides are reset (RST);
//   stall_after_up      after that many robot->server bytes, nothing more is relayed in
//                       either direction and nothing is closed (a silent partition);
//   cut_down_after      server->robot bytes past that offset are dropped and the robot's
//                       side is closed when the first of them arrives (the server's next
//                       reply, e.g. the final ACK, is lost; what the robot sent is relayed).
//   up_delay, down_delay  a one-way latency with jitter per direction (delay_line.h: a
//                       FIFO, byte order kept; 50 +- 10 ms each way is an RTT of 100 +- 20
//                       ms, RELIABILITY.md F3). The proxy reads ahead into the line, at
//                       most kMaxDelayedBytes per direction (then it stops reading, so TCP
//                       flow control reaches the sender); an end of stream is passed on
//                       after the bytes before it. Fault offsets count bytes read, so a
//                       reset also drops the bytes still in flight, as on a real path.
// Bounded: the destructor stops every relay within one 50 ms poll interval.
//
// Thread-safety: Queue and the counters are thread-safe.
#ifndef FEDEC_TESTS_RELIABILITY_FAULT_PROXY_H_
#define FEDEC_TESTS_RELIABILITY_FAULT_PROXY_H_

#include <atomic>
#include <cstdint>
#include <deque>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/base/net_address.h"
#include "common/base/statusor.h"
#include "common/net/socket.h"
#include "tests/reliability/delay_line.h"

namespace fedec::reliability {

struct FaultPlan {
  int64_t reset_after_up = -1;
  int64_t stall_after_up = -1;
  int64_t cut_down_after = -1;
  LinkDelay up_delay{};    // Robot->server.
  LinkDelay down_delay{};  // Server->robot.
  uint64_t delay_seed = 1;
};

class FaultProxy {
 public:
  static constexpr size_t kMaxDelayedBytes = 1 << 20;

  // Listens on `listen_host` (a veth address for the netns cases) at a free port.
  static StatusOr<std::unique_ptr<FaultProxy>> Start(const base::HostPort& upstream,
                                                     const std::string& listen_host = "127.0.0.1");
  ~FaultProxy();

  base::HostPort address() const { return {listen_host_, listener_.port()}; }
  void Queue(const FaultPlan& plan);
  // The plan for connections when the queue is empty (default: no fault).
  void SetDefaultPlan(const FaultPlan& plan);
  // Robot->server bytes relayed by the most recently finished connection.
  int64_t last_up_bytes() const { return last_up_bytes_.load(); }
  int faults_injected() const { return faults_.load(); }

 private:
  FaultProxy(const base::HostPort& upstream, std::string listen_host)
      : upstream_(upstream), listen_host_(std::move(listen_host)) {}
  void AcceptLoop();
  void Relay(net::Socket client, FaultPlan plan);

  base::HostPort upstream_;
  std::string listen_host_;
  net::Listener listener_;
  std::atomic<bool> stop_{false};
  std::thread accept_thread_;
  std::mutex mu_;
  std::deque<FaultPlan> plans_;
  FaultPlan default_plan_;
  std::list<std::thread> relays_;
  std::atomic<int64_t> last_up_bytes_{0};
  std::atomic<int> faults_{0};
};

}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_FAULT_PROXY_H_
