// fedec-server as a real process on loopback, driven by the protocol's client session.
#include <signal.h>
#include <sys/wait.h>

#include <limits>

#include "common/base/files.h"
#include "common/models/presets.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_format.h"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "tests/support/daemon_args.h"
#include "tests/support/daemon_process.h"

namespace fedec::testing {
namespace {

using ::testing::HasSubstr;
using std::chrono::milliseconds;

const std::string kServer = std::string(FEDEC_BINARY_DIR) + "/server/fedec-server";

class ServerDaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = *MakeTempDir("fedec_server_daemon_test");
    for (const char* robot : {"r1", "r2"}) {
      proto::Psk key = proto::RandomPsk();
      keys_.Set(robot, key);
      robot_keys_[robot] = key;
    }
    ASSERT_TRUE(keys_.Save(dir_ + "/keys.toml").ok());
    port_ = *PickFreeLoopbackPort();
  }
  void TearDown() override { RemoveTree(dir_); }

  StatusOr<DaemonProcess> StartServer() {
    ServerFlags f;
    f.listen = "127.0.0.1:" + std::to_string(port_);
    f.state_dir = dir_ + "/state";
    f.keys = dir_ + "/keys.toml";
    f.expected_robots = 2;
    f.min_robots = 1;
    f.embedding_dim = 4;
    f.handshake_timeout_s = 1;
    return DaemonProcess::Start("server", kServer, ServerArgv(f), dir_);
  }
  StatusOr<proto::ClientSession> Connect(const std::string& robot, const proto::Psk& key) {
    return proto::ClientSession::Connect(base::HostPort{"127.0.0.1", port_}, robot, key);
  }

  std::string dir_;
  uint16_t port_ = 0;
  proto::ServerKeys keys_;
  std::map<std::string, proto::Psk> robot_keys_;
};

TEST_F(ServerDaemonTest, NotifiesReadyAnswersStatusAndStopsCleanlyOnSigterm) {
  StatusOr<DaemonProcess> server = StartServer();
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(20000)).ok()) << server->LogTail();
  StatusOr<proto::ClientSession> session = Connect("r1", robot_keys_["r1"]);
  ASSERT_TRUE(session.ok()) << session.status() << server->LogTail();
  ASSERT_TRUE(session->Send(proto::StatusRequest{}).ok());
  StatusOr<proto::Message> reply = session->Receive();
  ASSERT_TRUE(reply.ok()) << reply.status();
  ASSERT_TRUE(std::holds_alternative<proto::StatusReply>(*reply));
  nlohmann::json status = nlohmann::json::parse(std::get<proto::StatusReply>(*reply).json);
  EXPECT_EQ(status["round"], 1);
  server->Signal(SIGTERM);
  StatusOr<int> exit = server->WaitForExit(milliseconds(10000));
  ASSERT_TRUE(exit.ok());
  EXPECT_TRUE(WIFEXITED(*exit) && WEXITSTATUS(*exit) == 0) << server->LogTail();
  EXPECT_THAT(server->notifications().back(), HasSubstr("STOPPING=1"));
}

TEST_F(ServerDaemonTest, RobotPresentingAnotherRobotsKeyIsRefused) {
  StatusOr<DaemonProcess> server = StartServer();
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(20000)).ok()) << server->LogTail();
  StatusOr<proto::ClientSession> impostor = Connect("r2", robot_keys_["r1"]);
  EXPECT_FALSE(impostor.ok());
  EXPECT_EQ(impostor.status().code(), StatusCode::kUnauthenticated) << impostor.status();
  StatusOr<proto::ClientSession> stranger = Connect("r9", robot_keys_["r1"]);
  EXPECT_EQ(stranger.status().code(), StatusCode::kUnauthenticated) << stranger.status();
  EXPECT_TRUE(Connect("r2", robot_keys_["r2"]).ok()) << "the server is still healthy";
}

TEST_F(ServerDaemonTest, UploadOfAWrongLayoutIsRefusedOverTheWire) {
  StatusOr<DaemonProcess> server = StartServer();
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(20000)).ok()) << server->LogTail();
  StatusOr<proto::ClientSession> session = Connect("r1", robot_keys_["r1"]);
  ASSERT_TRUE(session.ok()) << session.status();
  tensor::ModelState wrong;
  wrong.tensors.push_back({"w", {2}, {1, 2}, true});
  std::string blob = proto::EncodeBlob(wrong, proto::BlobKind::kFull, 0);
  proto::UploadBegin begin{1, "r1", 10, {1, 0, 0, 0}, proto::Sha256Of(blob), blob.size(), 1024};
  ASSERT_TRUE(session->Send(begin).ok());
  StatusOr<proto::Message> ack = session->Receive();
  ASSERT_TRUE(ack.ok() && std::holds_alternative<proto::ChunkAck>(*ack));
  ASSERT_TRUE(session->Send(proto::UploadChunk{1, 0, blob}).ok());
  StatusOr<proto::Message> reply = session->Receive();
  ASSERT_TRUE(reply.ok()) << reply.status();
  ASSERT_TRUE(std::holds_alternative<proto::Error>(*reply));
  EXPECT_EQ(std::get<proto::Error>(*reply).code, proto::ErrorCode::kRejectedUpdate);
  EXPECT_THAT(std::get<proto::Error>(*reply).text, HasSubstr("r1"));
}

TEST_F(ServerDaemonTest, UpdateHoldingANanIsRefusedAndNeverCounted) {
  StatusOr<DaemonProcess> server = StartServer();
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(20000)).ok()) << server->LogTail();
  StatusOr<proto::ClientSession> session = Connect("r1", robot_keys_["r1"]);
  ASSERT_TRUE(session.ok()) << session.status();
  // The preset's own layout, with one NaN.
  auto model = models::MakeModel("badgr-lite", 1);
  ASSERT_TRUE(model.ok());
  tensor::ModelState state = (*model)->ToModelState();
  state.tensors[3].values[5] = std::numeric_limits<float>::quiet_NaN();
  std::string blob = proto::EncodeBlob(state, proto::BlobKind::kFull, 0);
  proto::UploadBegin begin{1, "r1", 10, {1, 0, 0, 0}, proto::Sha256Of(blob), blob.size(),
                           1 << 20};
  ASSERT_TRUE(session->Send(begin).ok());
  StatusOr<proto::Message> ack = session->Receive();
  ASSERT_TRUE(ack.ok() && std::holds_alternative<proto::ChunkAck>(*ack));
  StatusOr<proto::Message> reply = UnknownError("no chunk sent");
  for (uint64_t offset = 0; offset < blob.size(); offset += 1 << 20) {
    ASSERT_TRUE(session->Send(proto::UploadChunk{1, offset, blob.substr(offset, 1 << 20)}).ok());
    reply = session->Receive();
    ASSERT_TRUE(reply.ok()) << reply.status();
  }
  ASSERT_TRUE(std::holds_alternative<proto::Error>(*reply));
  EXPECT_EQ(std::get<proto::Error>(*reply).code, proto::ErrorCode::kRejectedUpdate);
  EXPECT_THAT(std::get<proto::Error>(*reply).text, HasSubstr("nan"));
  ASSERT_TRUE(session->Send(proto::StatusRequest{}).ok());
  StatusOr<proto::Message> status = session->Receive();
  ASSERT_TRUE(status.ok() && std::holds_alternative<proto::StatusReply>(*status));
  EXPECT_EQ(nlohmann::json::parse(std::get<proto::StatusReply>(*status).json)["uploads_in_round"],
            0);
}

}  // namespace
}  // namespace fedec::testing
