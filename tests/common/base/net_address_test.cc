#include "common/base/net_address.h"

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

TEST(HostPort, ParsesHostsAndPorts) {
  EXPECT_EQ(*ParseHostPort("127.0.0.1:7070"), (HostPort{"127.0.0.1", 7070}));
  EXPECT_EQ(*ParseHostPort("localhost:0"), (HostPort{"localhost", 0}));
  EXPECT_EQ(*ParseHostPort("[::1]:65535"), (HostPort{"::1", 65535}));
}

TEST(HostPort, ToStringBracketsIpv6) {
  EXPECT_EQ((HostPort{"::1", 80}).ToString(), "[::1]:80");
  EXPECT_EQ((HostPort{"example", 80}).ToString(), "example:80");
}

struct BadAddress {
  const char* text;
  const char* why;
  friend void PrintTo(const BadAddress& b, std::ostream* os) { *os << b.text; }
};

class HostPortRejects : public ::testing::TestWithParam<BadAddress> {};

TEST_P(HostPortRejects, WithAMessageNamingTheAddress) {
  StatusOr<HostPort> r = ParseHostPort(GetParam().text);
  ASSERT_FALSE(r.ok()) << GetParam().text;
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  std::string message(r.status().message());
  EXPECT_NE(message.find(std::string("'") + GetParam().text + "'"), std::string::npos)
      << message;
  EXPECT_NE(message.find(GetParam().why), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(
    Table, HostPortRejects,
    ::testing::Values(BadAddress{"7070", "expected HOST:PORT"},
                      BadAddress{":7070", "host is empty"},
                      BadAddress{"host:", "port ''"},
                      BadAddress{"host:70000", "port '70000'"},
                      BadAddress{"host:12x", "port '12x'"},
                      BadAddress{"host:-1", "port '-1'"},
                      BadAddress{"::1:80", "must be bracketed"}));

}  // namespace
}  // namespace fedec::base
