// fedec-server's /metrics endpoint, scraped from a live process over HTTP.
#include <signal.h>

#include <limits>

#include "common/models/presets.h"
#include "common/net/socket.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "tests/support/daemon_args.h"
#include "tests/support/daemon_process.h"

namespace fedec::testing {
namespace {

using std::chrono::milliseconds;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kServer = std::string(FEDEC_BINARY_DIR) + "/server/fedec-server";

StatusOr<std::string> HttpGet(uint16_t port, const std::string& request) {
  ASSIGN_OR_RETURN(net::Socket socket,
                   net::Socket::Connect({"127.0.0.1", port}, milliseconds(2000)));
  RETURN_IF_ERROR(socket.WriteAll(request, milliseconds(2000)));
  std::string reply;
  char buffer[4096];
  while (true) {
    ASSIGN_OR_RETURN(size_t n, socket.ReadSome(buffer, sizeof(buffer), milliseconds(5000)));
    if (n == 0) return reply;
    reply.append(buffer, n);
  }
}

TEST(MetricsEndpoint, LiveServerCountsConnectionsBytesAndRejectedUploads) {
  const std::string dir = *MakeTempDir("fedec_metrics_endpoint_test");
  proto::ServerKeys keys;
  const proto::Psk key = proto::RandomPsk();
  keys.Set("r1", key);
  ASSERT_TRUE(keys.Save(dir + "/keys.toml").ok());
  const uint16_t port = *PickFreeLoopbackPort();
  const uint16_t metrics_port = *PickFreeLoopbackPort();
  ServerFlags flags;
  flags.listen = "127.0.0.1:" + std::to_string(port);
  flags.state_dir = dir + "/state";
  flags.keys = dir + "/keys.toml";
  flags.expected_robots = 2;
  flags.min_robots = 1;
  flags.embedding_dim = 4;
  flags.metrics_listen = "127.0.0.1:" + std::to_string(metrics_port);
  StatusOr<DaemonProcess> server = DaemonProcess::Start("server", kServer, ServerArgv(flags), dir);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(20000)).ok()) << server->LogTail();

  // One robot connects and uploads a model holding a NaN: refused as invalid_update.
  StatusOr<proto::ClientSession> session =
      proto::ClientSession::Connect({"127.0.0.1", port}, "r1", key);
  ASSERT_TRUE(session.ok()) << session.status();
  auto model = models::MakeModel("badgr-lite", 1);
  ASSERT_TRUE(model.ok());
  tensor::ModelState state = (*model)->ToModelState();
  state.tensors[0].values[0] = std::numeric_limits<float>::quiet_NaN();
  std::string blob = proto::EncodeBlob(state, proto::BlobKind::kFull, 0);
  proto::UploadBegin begin{1,
                           "r1",
                           10,
                           {1, 0, 0, 0},
                           proto::Sha256Of(blob),
                           blob.size(),
                           static_cast<uint32_t>(blob.size())};
  ASSERT_TRUE(session->Send(begin).ok());
  ASSERT_TRUE(session->Receive().ok());
  ASSERT_TRUE(session->Send(proto::UploadChunk{1, 0, blob}).ok());
  StatusOr<proto::Message> reply = session->Receive();
  ASSERT_TRUE(reply.ok() && std::holds_alternative<proto::Error>(*reply));

  StatusOr<std::string> scrape = HttpGet(metrics_port, "GET /metrics HTTP/1.1\r\n\r\n");
  ASSERT_TRUE(scrape.ok()) << scrape.status() << server->LogTail();
  EXPECT_THAT(*scrape, StartsWith("HTTP/1.0 200 OK\r\n"));
  EXPECT_THAT(*scrape, HasSubstr("Content-Type: text/plain; version=0.0.4"));
  EXPECT_THAT(*scrape, HasSubstr("\nfedec_open_round 1\n"));
  EXPECT_THAT(*scrape, HasSubstr("\nfedec_robots_connected 1\n"));
  EXPECT_THAT(*scrape, HasSubstr("\nfedec_uploads_rejected_total{reason=\"invalid_update\"} 1\n"));
  EXPECT_THAT(*scrape, HasSubstr("\nfedec_uploads_accepted_total 0\n"));
  const size_t at = scrape->find("\nfedec_received_bytes_total ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GT(std::stoull(scrape->substr(at + 28)), blob.size()) << "the chunk was counted";

  // Garbage gets a 400 and the endpoint keeps serving.
  StatusOr<std::string> bad = HttpGet(metrics_port, "\x16\x03\x01 garbage\r\n\r\n");
  ASSERT_TRUE(bad.ok()) << bad.status();
  EXPECT_THAT(*bad, StartsWith("HTTP/1.0 400"));
  session->Close();
  StatusOr<std::string> again = HttpGet(metrics_port, "GET /metrics HTTP/1.0\r\n\r\n");
  ASSERT_TRUE(again.ok());
  EXPECT_THAT(*again, HasSubstr("fedec_open_round 1\n"));

  server->Signal(SIGTERM);
  ASSERT_TRUE(server->WaitForExit(milliseconds(10000)).ok());
  RemoveTree(dir);
}

}  // namespace
}  // namespace fedec::testing
