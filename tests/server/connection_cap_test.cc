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
  int cap;
};

TEST(ConnectionCap, LowersMaxConnectionsToWhatTheDescriptorsHold) {
  const Case cases[] = {
      {"unlimited descriptors: the configured cap", 4096, std::nullopt, 12, 4096},
      {"systemd's LimitNOFILE=65536 holds the default 4096", 4096, 65536, 12, 4096},
      {"ulimit -n 1024: (1024 - 12 - 16) / 2", 4096, 1024, 12, 498},
      {"a small configured cap stays", 10, 1024, 12, 10},
      {"an odd spare descriptor does not make a connection", 4096, 53, 12, 12},
      {"no spare descriptors: still one connection", 4096, 20, 12, 1},
      {"a limit below what is open: still one", 4096, 8, 12, 1},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(ConnectionCap(c.max_connections, c.limit, c.at_start), c.cap) << c.what;
  }
}

TEST(ConnectionCap, TheWantedLimitServesMaxConnectionsInFull) {
  for (const int max_connections : {1, 10, 4096}) {
    const int64_t wanted = DescriptorsWanted(max_connections, 12);
    EXPECT_EQ(ConnectionCap(max_connections, wanted, 12), max_connections);
    EXPECT_LT(ConnectionCap(max_connections + 1, wanted, 12), max_connections + 1);
  }
}

}  // namespace
}  // namespace fedec::server
