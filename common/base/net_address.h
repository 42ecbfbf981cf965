// HostPort: a "HOST:PORT" network address as written in configs and flags
// ("127.0.0.1:7070", "localhost:7070", "[::1]:7070"). Parsing only; resolving and
// connecting live in common/net.
//
// Thread-safety: a value type.
#ifndef FEDEC_COMMON_BASE_NET_ADDRESS_H_
#define FEDEC_COMMON_BASE_NET_ADDRESS_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/statusor.h"

namespace fedec::base {

struct HostPort {
  std::string host;  // Without brackets for IPv6.
  uint16_t port = 0;

  // "host:port", bracketing IPv6 hosts.
  std::string ToString() const;
  friend bool operator==(const HostPort&, const HostPort&) = default;
};

// Parses "HOST:PORT"; the port must be 0-65535 and the host non-empty.
StatusOr<HostPort> ParseHostPort(std::string_view text);

// ParseHostPort's verdict alone, for config validators.
Status ValidateHostPort(std::string_view text);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_NET_ADDRESS_H_
