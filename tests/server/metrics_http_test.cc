#include "server/metrics_http.h"

#include <string>

#include "common/net/socket.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::server {
namespace {

using std::chrono::milliseconds;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string Render() { return "fedec_open_round 1\n"; }

struct RequestCase {
  const char* name;
  std::string head;
  int status;
};

class ReplyToRequestTest : public ::testing::TestWithParam<RequestCase> {};

TEST_P(ReplyToRequestTest, AnswersWithTheExpectedStatus) {
  const RequestCase& c = GetParam();
  HttpReply reply = ReplyToRequest(c.head, Render);
  EXPECT_EQ(reply.status, c.status) << c.name;
  if (c.status == 200) {
    EXPECT_EQ(reply.body, Render());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Requests, ReplyToRequestTest,
    ::testing::Values(
        RequestCase{"Get", "GET /metrics HTTP/1.1\r\nHost: x\r\n\r\n", 200},
        RequestCase{"GetHttp10BareNewlines", "GET /metrics HTTP/1.0\n\n", 200},
        RequestCase{"QueryIgnored", "GET /metrics?x=1 HTTP/1.1\r\n\r\n", 200},
        RequestCase{"OtherPath", "GET / HTTP/1.1\r\n\r\n", 404},
        RequestCase{"PrefixPath", "GET /metricsX HTTP/1.1\r\n\r\n", 404},
        RequestCase{"Post", "POST /metrics HTTP/1.1\r\n\r\n", 405}, RequestCase{"Empty", "", 400},
        RequestCase{"NoNewline", "GET /metrics HTTP/1.1", 400},
        RequestCase{"TwoWords", "GET /metrics\r\n\r\n", 400},
        RequestCase{"FourWords", "GET /metrics HTTP/1.1 x\r\n\r\n", 400},
        RequestCase{"DoubleSpace", "GET  /metrics HTTP/1.1\r\n\r\n", 400},
        RequestCase{"Http2", "GET /metrics HTTP/2.0\r\n\r\n", 400},
        RequestCase{"NotHttp", "GET /metrics SMTP/1.0\r\n\r\n", 400},
        RequestCase{"RelativeTarget", "GET metrics HTTP/1.1\r\n\r\n", 400},
        RequestCase{"ControlByte", std::string("GET /met\x01rics HTTP/1.1\r\n\r\n"), 400},
        RequestCase{"NulByte", std::string("GET /metrics\0 HTTP/1.1\r\n\r\n", 26), 400},
        RequestCase{"Binary", std::string("\x16\x03\x01\x02\x00\x01\x00\n\n", 9), 400}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(FormatHttpResponse, HasStatusLineLengthAndPrometheusContentType) {
  std::string ok = FormatHttpResponse({200, "abc\n"});
  EXPECT_EQ(ok,
            "HTTP/1.0 200 OK\r\nContent-Type: text/plain; version=0.0.4; charset=utf-8\r\n"
            "Content-Length: 4\r\nConnection: close\r\n\r\nabc\n");
  EXPECT_THAT(FormatHttpResponse({404, "x"}), StartsWith("HTTP/1.0 404 Not Found\r\n"));
}

class MetricsHttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    MetricsHttpOptions options;
    options.request_timeout = milliseconds(300);
    auto server = MetricsHttpServer::Start({"127.0.0.1", 0}, Render, options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
  }
  // Sends `request` and returns everything the server answers until it closes.
  std::string Exchange(const std::string& request) {
    auto socket = net::Socket::Connect({"127.0.0.1", server_->port()}, milliseconds(1000));
    EXPECT_TRUE(socket.ok()) << socket.status();
    if (!socket.ok()) return "";
    if (!request.empty()) {
      EXPECT_TRUE(socket->WriteAll(request, milliseconds(1000)).ok());
    }
    std::string reply;
    char buffer[4096];
    while (true) {
      StatusOr<size_t> n = socket->ReadSome(buffer, sizeof(buffer), milliseconds(3000));
      if (!n.ok() || *n == 0) break;
      reply.append(buffer, *n);
    }
    return reply;
  }
  std::unique_ptr<MetricsHttpServer> server_;
};

TEST_F(MetricsHttpServerTest, ServesMetricsOverTcp) {
  std::string reply = Exchange("GET /metrics HTTP/1.1\r\nHost: localhost\r\n\r\n");
  EXPECT_THAT(reply, StartsWith("HTTP/1.0 200 OK\r\n"));
  EXPECT_THAT(reply, HasSubstr("\r\n\r\nfedec_open_round 1\n"));
}

TEST_F(MetricsHttpServerTest, SilentClientIsDroppedAtTheTimeoutAndTheNextIsServed) {
  EXPECT_EQ(Exchange(""), "");
  EXPECT_THAT(Exchange("GET /metrics HTTP/1.0\r\n\r\n"), StartsWith("HTTP/1.0 200 OK"));
}

TEST_F(MetricsHttpServerTest, EndlessHeadGets400WithoutBeingBufferedWhole) {
  std::string huge = "GET /metrics HTTP/1.1\r\nX: " + std::string(4 * kMaxRequestBytes, 'a');
  EXPECT_THAT(Exchange(huge), StartsWith("HTTP/1.0 400 Bad Request"));
  EXPECT_THAT(Exchange("GET /metrics HTTP/1.0\r\n\r\n"), StartsWith("HTTP/1.0 200 OK"));
}

}  // namespace
}  // namespace fedec::server
