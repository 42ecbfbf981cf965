#include "common/base/net_address.h"

#include <charconv>

#include "fmt/format.h"

namespace fedec::base {

std::string HostPort::ToString() const {
  if (host.find(':') != std::string::npos) return fmt::format("[{}]:{}", host, port);
  return fmt::format("{}:{}", host, port);
}

StatusOr<HostPort> ParseHostPort(std::string_view text) {
  auto bad = [text](std::string_view why) {
    return InvalidArgumentError(fmt::format("address '{}': {}", text, why));
  };
  size_t colon = text.rfind(':');
  if (colon == std::string_view::npos) return bad("expected HOST:PORT");
  std::string_view host = text.substr(0, colon);
  std::string_view port_text = text.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  } else if (host.find(':') != std::string_view::npos) {
    return bad("an IPv6 host must be bracketed, as in [::1]:7070");
  }
  if (host.empty()) return bad("the host is empty");
  unsigned port = 0;
  auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (port_text.empty() || ec != std::errc() || end != port_text.data() + port_text.size() ||
      port > 65535) {
    return bad(fmt::format("port '{}' is not a number from 0 to 65535", port_text));
  }
  return HostPort{std::string(host), static_cast<uint16_t>(port)};
}

Status ValidateHostPort(std::string_view text) { return ParseHostPort(text).status(); }

}  // namespace fedec::base
