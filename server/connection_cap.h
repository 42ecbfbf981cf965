// ConnectionCap: how many robot connections fedec-server serves at once. It is the
// configured max_connections, lowered when the process's descriptor limit could not hold
// that many next to the server's own descriptors: each connection costs its socket
// (kDescriptorsPerConnection), the files that uploads have open at once cost
// `file_slots` (the store opens an upload file only inside a group-commit batch, at most
// one per worker, and the aggregation reads at most one per aggregation thread), and
// kReservedDescriptors stay free for the state store, SQLite's journal, the event loop's
// epoll and eventfd, the metrics endpoint and the files a round writes. Without the cap,
// a flood of connections that never authenticate takes every descriptor and an
// authenticated robot's next chunk cannot open its file (RELIABILITY.md A10); with it,
// the flood's surplus is closed on arrival.
//
// Thread-safety: pure functions.
#ifndef FEDEC_SERVER_CONNECTION_CAP_H_
#define FEDEC_SERVER_CONNECTION_CAP_H_

#include <cstdint>
#include <optional>

namespace fedec::server {

inline constexpr int kDescriptorsPerConnection = 1;
inline constexpr int kReservedDescriptors = 16;

// `descriptor_limit`: the soft RLIMIT_NOFILE (nullopt = unlimited); `descriptors_at_start`:
// those the server had open before its first connection; `file_slots`: upload files
// open at once at most (worker_threads + aggregation_threads). At least 1.
int ConnectionCap(int max_connections, std::optional<int64_t> descriptor_limit,
                  int descriptors_at_start, int file_slots);

// The descriptor limit that lets max_connections be served in full.
int64_t DescriptorsWanted(int max_connections, int descriptors_at_start, int file_slots);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_CONNECTION_CAP_H_
