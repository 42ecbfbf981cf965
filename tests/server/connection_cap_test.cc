#include "server/connection_cap.h"

#include <optional>

#include "gtest/gtest.h"

namespace fedec::server {
namespace {

struct Case {
  const char* what;
  int max_connections;
  std::optional<int64_t> limit;
  int at_start;
  int file_slots;
  int cap;
};

TEST(ConnectionCap, LowersMaxConnectionsToWhatTheDescriptorsHold) {
  const Case cases[] = {
      {"unlimited descriptors: the configured cap", 4096, std::nullopt, 12, 18, 4096},
      {"systemd's LimitNOFILE=65536 holds the default 4096", 4096, 65536, 12, 18, 4096},
      {"ulimit -n 1024: 1024 - 12 - 16 - 18 file slots", 4096, 1024, 12, 18, 978},
      {"a hard limit of 20000 holds 10000 robots", 10064, 20000, 12, 18, 10064},
      {"a small configured cap stays", 10, 1024, 12, 18, 10},
      {"no spare descriptors: still one connection", 4096, 46, 12, 18, 1},
      {"a limit below what is open: still one", 4096, 8, 12, 18, 1},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(ConnectionCap(c.max_connections, c.limit, c.at_start, c.file_slots), c.cap)
        << c.what;
  }
}

TEST(ConnectionCap, TheWantedLimitServesMaxConnectionsInFull) {
  for (const int max_connections : {1, 10, 4096}) {
    const int64_t wanted = DescriptorsWanted(max_connections, 12, 18);
    EXPECT_EQ(ConnectionCap(max_connections, wanted, 12, 18), max_connections);
    EXPECT_LT(ConnectionCap(max_connections + 1, wanted, 12, 18), max_connections + 1);
  }
}

}  // namespace
}  // namespace fedec::server
