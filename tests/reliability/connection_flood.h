// ConnectionFlood: many connections that never authenticate (RELIABILITY.md A8, A10):
// slowloris ones that trickle a HELLO one byte per interval, and silent ones that send
// nothing. Tick() advances them without blocking; each records how long after its
// connect the server closed it. Bounded: a fixed number of connections, and Run stops at
// its deadline whether or not the server closed them.
//
// Thread-safety: one thread.
#ifndef FEDEC_TESTS_RELIABILITY_CONNECTION_FLOOD_H_
#define FEDEC_TESTS_RELIABILITY_CONNECTION_FLOOD_H_

#include <chrono>
#include <string>
#include <vector>

#include "common/base/net_address.h"
#include "common/net/socket.h"

namespace fedec::reliability {

struct FloodResult {
  int opened = 0;
  int refused = 0;        // connect() failed (the server's backlog or fd limit).
  int closed = 0;         // Closed by the server before the deadline.
  std::vector<double> close_s;  // Seconds from connect to the server's close.
};

// Opens `slow` trickling and `silent` idle connections to `server` and waits until the
// server closed all of them or `deadline` (from the last connect) passed; `byte_interval`
// paces the trickle.
FloodResult RunConnectionFlood(const base::HostPort& server, int slow, int silent,
                               std::chrono::milliseconds byte_interval,
                               std::chrono::milliseconds deadline);

}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_CONNECTION_FLOOD_H_
