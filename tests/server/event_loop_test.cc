// ConnectionLoop over loopback: robots authenticate, upload and wait for their models
// on a fixed number of threads whatever their number; a waiting robot hears heartbeats;
// a connection that never authenticates is closed at the handshake deadline.
#include "server/event_loop.h"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "tests/support/process_sample.h"
#include "gtest/gtest.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/upload.h"

namespace fedec::server {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

proto::Psk KeyOf(const std::string& robot) {
  proto::Psk k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(robot.back() + i);
  return k;
}

tensor::ModelState ModelOf(float value) {
  tensor::ModelState m;
  m.tensors.push_back({"w", {3}, {value, value, value}, true});
  return m;
}

// A Federation over a StateStore in a temporary directory, a loop serving it on a
// thread of its own, and the round thread's job (closing the round, telling the loop).
class EventLoopTest : public ::testing::Test {
 protected:
  void Start(int robots, ConnectionLoopOptions options) {
    char tmpl[] = "/tmp/fedec_event_loop_test.XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    auto store = StateStore::Open(dir_);
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
    FederationOptions f;
    f.policy = RoundPolicy{robots, robots, seconds(60)};
    f.fed_ec.eps = 1.0;
    f.fed_ec.embedding_limits.dim = 4;
    f.layout = ModelOf(0);
    auto federation = Federation::Create(store_.get(), f, base::Clock::Real());
    ASSERT_TRUE(federation.ok()) << federation.status();
    federation_ = std::move(*federation);
    auto listener = net::Listener::Bind({"127.0.0.1", 0});
    ASSERT_TRUE(listener.ok()) << listener.status();
    listener_ = std::move(*listener);
    lookup_ = [](const std::string& robot) { return StatusOr<proto::Psk>(KeyOf(robot)); };
    auto loop = ConnectionLoop::Create(&listener_, {federation_.get(), &lookup_, nullptr},
                                       options, base::Clock::Real(),
                                       [](const Status& s) { ADD_FAILURE() << s; });
    ASSERT_TRUE(loop.ok()) << loop.status();
    loop_ = std::move(*loop);
    runner_ = std::thread([this] {
      while (!stop_) {
        loop_->RunOnce(milliseconds(20));
        StatusOr<bool> closed = federation_->CloseRoundIfDue();
        if (closed.ok() && *closed) loop_->NotifyRoundClosed(federation_->open_round() - 1);
      }
    });
  }
  void TearDown() override {
    stop_ = true;
    if (runner_.joinable()) runner_.join();
    if (loop_) loop_->Stop();
    loop_.reset();
    federation_.reset();
    store_.reset();
    if (!dir_.empty()) std::system(("rm -rf " + dir_).c_str());
  }
  StatusOr<proto::ClientSession> Connect(const std::string& robot) {
    proto::SessionOptions options;
    options.io_timeout = seconds(20);
    return proto::ClientSession::Connect({"127.0.0.1", listener_.port()}, robot, KeyOf(robot),
                                         options);
  }
  static Status UploadAndAsk(proto::ClientSession& s, const std::string& robot, float value) {
    const std::string blob = proto::EncodeBlob(ModelOf(value), proto::BlobKind::kFull, 0);
    proto::UploadBegin begin = proto::MakeUploadBegin(1, robot, 100, {0, 1, 1, 1}, blob);
    RETURN_IF_ERROR(proto::SendUpload(s, begin, blob).status());
    return s.Send(proto::ModelRequest{0});
  }

  std::string dir_;
  std::unique_ptr<StateStore> store_;
  std::unique_ptr<Federation> federation_;
  net::Listener listener_;
  proto::KeyLookup lookup_;
  std::unique_ptr<ConnectionLoop> loop_;
  std::atomic<bool> stop_{false};
  std::thread runner_;
};

int64_t ThreadsNow() {
  StatusOr<testing::ProcessSample> s = testing::SampleProcess(::getpid());
  return s.ok() ? s->threads : -1;
}

TEST_F(EventLoopTest, ManyRobotsUploadAndWaitOnAFixedNumberOfThreads) {
  constexpr int kRobots = 40;
  const int64_t threads_before = ThreadsNow();  // This test's thread only.
  ConnectionLoopOptions options;
  options.worker_threads = 3;
  options.max_model_sends = 4;  // Fewer than the robots: they take turns.
  Start(kRobots, options);
  std::vector<std::optional<proto::ClientSession>> sessions(kRobots);
  for (int i = 0; i < kRobots - 1; ++i) {  // All but the last: the round stays open.
    const std::string robot = "robot-" + std::to_string(i);
    StatusOr<proto::ClientSession> s = Connect(robot);
    ASSERT_TRUE(s.ok()) << s.status();
    sessions[i].emplace(std::move(*s));
    ASSERT_TRUE(UploadAndAsk(*sessions[i], robot, static_cast<float>(i)).ok());
  }
  // 39 robots connected and waiting for their models: the loop, its 3 workers, no more.
  EXPECT_EQ(loop_->connections(), static_cast<size_t>(kRobots - 1));
  EXPECT_EQ(ThreadsNow(), threads_before + 1 + 3);
  const std::string last = "robot-" + std::to_string(kRobots - 1);
  StatusOr<proto::ClientSession> s = Connect(last);
  ASSERT_TRUE(s.ok()) << s.status();
  sessions[kRobots - 1].emplace(std::move(*s));
  ASSERT_TRUE(UploadAndAsk(*sessions[kRobots - 1], last, kRobots - 1).ok());
  for (int i = 0; i < kRobots; ++i) {
    StatusOr<proto::Message> m = sessions[i]->Receive();
    while (m.ok() && std::holds_alternative<proto::Heartbeat>(*m)) m = sessions[i]->Receive();
    ASSERT_TRUE(m.ok()) << m.status();
    auto* model = std::get_if<proto::ModelMsg>(&*m);
    ASSERT_NE(model, nullptr) << proto::MessageTypeName(proto::TypeOf(*m));
    EXPECT_EQ(model->round, 1u);
    ASSERT_NE(model->cluster_id, proto::kNoiseCluster);
    StatusOr<proto::Blob> blob = proto::DecodeBlob(model->blob);
    ASSERT_TRUE(blob.ok()) << blob.status();
    // The mean of 0..39 with equal weights.
    EXPECT_NEAR(blob->state.tensors[0].values[0], 19.5f, 1e-4);
  }
  EXPECT_EQ(ThreadsNow(), threads_before + 1 + 3);
}

TEST_F(EventLoopTest, WaitingRobotHearsHeartbeatsWhileTheRoundIsOpen) {
  ConnectionLoopOptions options;
  options.worker_threads = 2;
  options.heartbeat_interval = milliseconds(50);
  Start(/*robots=*/2, options);
  StatusOr<proto::ClientSession> s = Connect("robot-a");
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_TRUE(UploadAndAsk(*s, "robot-a", 1).ok());
  for (int i = 0; i < 3; ++i) {
    StatusOr<proto::Message> m = s->Receive();
    ASSERT_TRUE(m.ok()) << m.status();
    EXPECT_TRUE(std::holds_alternative<proto::Heartbeat>(*m));
  }
}

TEST_F(EventLoopTest, SilentConnectionIsClosedAtTheHandshakeDeadline) {
  ConnectionLoopOptions options;
  options.timeouts.handshake = milliseconds(300);
  Start(/*robots=*/2, options);
  const auto start = std::chrono::steady_clock::now();
  StatusOr<net::Socket> raw = net::Socket::Connect({"127.0.0.1", listener_.port()}, seconds(5));
  ASSERT_TRUE(raw.ok()) << raw.status();
  char buffer[256];
  // The server writes ERROR TIMEOUT (best effort) and closes: read until end of stream.
  StatusOr<size_t> n = raw->ReadSome(buffer, sizeof(buffer), seconds(10));
  while (n.ok() && *n > 0) n = raw->ReadSome(buffer, sizeof(buffer), seconds(10));
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(waited_s, 0.25);
  EXPECT_LT(waited_s, 5.0) << "closed at the deadline, not at the 10 s read timeout";
}

}  // namespace
}  // namespace fedec::server
