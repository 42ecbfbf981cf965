// RobotDaemon (robot_daemon.cc, robot_daemon_loop.cc) against a real fedec-server running
// on a thread of this process (server::ServerDaemon on 127.0.0.1:0), the robot's time on a
// FakeClock: its backoff waits and its throttle's sleeps advance the fake clock at once, so
// retries are tested without sleeping, and the clock says how long the robot would have
// waited.
//
// Both daemons stop on the process-wide base::ShutdownRequested(); each test requests it at
// its end (to stop the server thread), so every TEST needs a process of its own. ctest gives
// it one (gtest_discover_tests runs each test alone); by hand, run one --gtest_filter at a
// time.
#include "robot/robot_daemon.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <thread>

#include "common/base/clock.h"
#include "common/base/service_notifier.h"
#include "common/base/shutdown.h"
#include "common/data/dataset.h"
#include "common/data/dataset_writer.h"
#include "fmt/format.h"
#include "gtest/gtest.h"
#include "proto_bin/handshake.h"
#include "proto_bin/key_files.h"
#include "robot/robot_state.h"
#include "robot/update_encoder.h"
#include "server/server_daemon.h"
#include "server/state_store.h"
#include "tests/common/data/test_samples.h"

namespace fedec::robot {
namespace {

using std::chrono::seconds;

std::string TempDir() { return data::testing_util::MakeTempDir(); }

// A dataset folder of `rows` small WayFAST samples (the trainer resizes them to the
// preset's input).
std::string WriteDataset(int rows) {
  const std::string dir = TempDir();
  auto writer = data::DatasetWriter::Create(dir);
  EXPECT_TRUE(writer.ok()) << writer.status();
  for (int i = 0; i < rows; ++i) {
    EXPECT_TRUE((*writer)->Append(data::testing_util::MakeSample(i, false, 24, 32)).ok());
  }
  EXPECT_TRUE((*writer)->Finish().ok());
  return dir;
}

// Appends `rows` more samples to the folder, as `fedec import --append` does between two
// of the robot's rounds (both go through DatasetWriter::OpenForAppend).
void AppendRows(const std::string& dir, int first, int rows) {
  auto writer = data::DatasetWriter::OpenForAppend(dir);
  ASSERT_TRUE(writer.ok()) << writer.status();
  for (int i = first; i < first + rows; ++i) {
    ASSERT_TRUE((*writer)->Append(data::testing_util::MakeSample(i, false, 24, 32)).ok());
  }
  ASSERT_TRUE((*writer)->Finish().ok());
}

// fedec-server's daemon on a thread of this process, with a key for each robot.
class InProcessServer {
 public:
  // `tune` adjusts the server's config (round size, norms) before it starts.
  InProcessServer(const std::vector<std::string>& robots,
                  const std::function<void(server::ServerConfig&)>& tune) {
    dir_ = TempDir();
    proto::ServerKeys keys;
    for (const std::string& robot : robots) {
      const proto::Psk psk = proto::RandomPsk();
      keys.Set(robot, psk);
      EXPECT_TRUE(proto::WriteRobotKeyFile(KeyFile(robot), {robot, psk}).ok());
    }
    server::ServerConfig config;
    config.keys = dir_ + "/server-keys.toml";
    config.state_dir = dir_ + "/state";
    config.listen = "127.0.0.1:0";
    config.metrics_listen = "";
    config.model = "wayfast-lite";
    config.expected_robots = 1;
    config.min_robots = 1;
    config.min_pts = 1;
    config.eps = "1";
    config.round_deadline_s = 60;
    tune(config);
    EXPECT_TRUE(keys.Save(config.keys).ok());
    std::promise<uint16_t> port;
    std::future<uint16_t> ready = port.get_future();
    thread_ = std::thread([config, &port, this] {
      StatusOr<std::unique_ptr<server::ServerDaemon>> daemon =
          server::ServerDaemon::Start(config, base::Clock::Real());
      if (!daemon.ok()) {
        ADD_FAILURE() << daemon.status();
        return port.set_value(0);
      }
      port.set_value((*daemon)->port());
      base::ServiceNotifier notifier(base::Clock::Real());
      run_status_ = (*daemon)->Run(&notifier);
    });
    port_ = ready.get();
  }
  ~InProcessServer() {
    base::RequestShutdown();
    thread_.join();
    EXPECT_TRUE(run_status_.ok()) << run_status_;
  }

  std::string address() const { return fmt::format("127.0.0.1:{}", port_); }
  std::string KeyFile(const std::string& robot) const { return dir_ + "/" + robot + ".key"; }
  std::string state_dir() const { return dir_ + "/state"; }
  uint16_t port() const { return port_; }

 private:
  std::string dir_;
  uint16_t port_ = 0;
  std::thread thread_;
  Status run_status_;
};

RobotConfig Robot(const std::string& id, const InProcessServer& server, const std::string& data) {
  RobotConfig c;
  c.id = id;
  c.key_file = server.KeyFile(id);
  c.server = server.address();
  c.data = data;
  c.state_dir = TempDir() + "/state";
  c.model = "wayfast-lite";
  c.local_epochs = 1;
  c.batch = 4;
  c.rounds = 1;
  c.upload_mbps = 1000;  // The throttle sleeps on the fake clock; keep them short.
  c.io_timeout_s = 20;
  return c;
}

Status RunDaemon(const RobotConfig& config, base::Clock* clock) {
  ASSIGN_OR_RETURN(std::unique_ptr<RobotDaemon> daemon, RobotDaemon::Start(config, clock));
  base::ServiceNotifier notifier(clock);
  return daemon->Run(&notifier);
}

// A FakeClock whose sleeps also take 20 ms of real time: a robot that retries without
// training in between (a joiner) must not spin against the in-process server.
class YieldingFakeClock final : public base::Clock {
 public:
  std::chrono::nanoseconds Now() const override { return fake_.Now(); }
  int64_t WallUnixMs() const override { return fake_.WallUnixMs(); }
  void SleepFor(std::chrono::nanoseconds d) override {
    fake_.SleepFor(d);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::chrono::nanoseconds total_slept() const { return fake_.total_slept(); }

 private:
  base::FakeClock fake_;
};

// Requests shutdown once `clock` has slept at least `after`: stops a robot that would
// otherwise retry forever. The test times out if the robot never waits that long.
std::thread StopAfterSleeping(const base::FakeClock& clock, std::chrono::nanoseconds after) {
  return std::thread([&clock, after] {
    while (clock.total_slept() < after) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    base::RequestShutdown();
  });
}

TEST(RobotDaemon, StartRefusesTheKeyFileOfAnotherRobot) {
  InProcessServer server({"r1", "r2"}, [](server::ServerConfig&) {});
  RobotConfig config = Robot("r1", server, WriteDataset(4));
  config.key_file = server.KeyFile("r2");
  base::FakeClock clock;
  StatusOr<std::unique_ptr<RobotDaemon>> daemon = RobotDaemon::Start(config, &clock);
  ASSERT_FALSE(daemon.ok());
  EXPECT_EQ(daemon.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(daemon.status().message().find("robot r2's, not r1's"), std::string::npos)
      << daemon.status();
}

TEST(RobotDaemon, OneRoundUploadsInstallsTheClusterModelAndSavesIt) {
  InProcessServer server({"r1"}, [](server::ServerConfig&) {});
  const RobotConfig config = Robot("r1", server, WriteDataset(8));
  base::FakeClock clock;
  ASSERT_TRUE(RunDaemon(config, &clock).ok());
  StatusOr<RobotState> state = LoadRobotState(config.state_dir);
  ASSERT_TRUE(state.ok()) << state.status();
  EXPECT_EQ(state->rounds_done, 1);
  EXPECT_EQ(state->last_closed_round, 1);
  EXPECT_EQ(state->base_round, 1) << "the cluster model of a round it took part in";
  EXPECT_FALSE(state->pending) << "acknowledged and aggregated: nothing left to send";
  ASSERT_TRUE(state->model && state->base);
  // Exact: the installed model and the saved base are the same decoded blob.
  EXPECT_EQ(state->model->tensors, state->base->tensors);
}

// The continual-learning loop: rows appended to the robot's folder between two rounds are
// trained on in the next one, without restarting the daemon's configuration. What the
// server recorded of each upload (its sample count) says what the robot trained on.
TEST(RobotDaemon, NextRoundTrainsOnTheRowsAppendedToItsFolder) {
  std::string server_state;
  RobotConfig config;
  {
    InProcessServer server({"r1"}, [](server::ServerConfig&) {});
    server_state = server.state_dir();
    config = Robot("r1", server, WriteDataset(8));
    base::FakeClock clock;
    ASSERT_TRUE(RunDaemon(config, &clock).ok());
    AppendRows(config.data, 8, 12);
    config.rounds = 2;
    ASSERT_TRUE(RunDaemon(config, &clock).ok());
  }
  StatusOr<std::unique_ptr<server::StateStore>> store = server::StateStore::Open(server_state);
  ASSERT_TRUE(store.ok()) << store.status();
  int64_t trained[3] = {0, 0, 0};
  for (int round : {1, 2}) {
    StatusOr<std::vector<server::UploadRecord>> uploads = (*store)->ListCommittedUploads(round);
    ASSERT_TRUE(uploads.ok()) << uploads.status();
    ASSERT_EQ(uploads->size(), 1u) << "round " << round;
    trained[round] = static_cast<int64_t>((*uploads)[0].manifest.num_samples);
  }
  // The training split of 8 rows, then of 20 (data::SplitDataset: a row's side never
  // changes as the folder grows, so round 2 holds round 1's rows and most new ones).
  StatusOr<std::unique_ptr<data::Dataset>> grown = data::Dataset::Open(config.data);
  ASSERT_TRUE(grown.ok());
  ASSERT_EQ((*grown)->size(), 20u);
  EXPECT_LE(trained[1], 8);
  EXPECT_GT(trained[2], trained[1]);
  EXPECT_LE(trained[2], trained[1] + 12);
  StatusOr<RobotState> state = LoadRobotState(config.state_dir);
  ASSERT_TRUE(state.ok()) << state.status();
  EXPECT_EQ(state->rounds_done, 2);
}

TEST(RobotDaemon, ARestartWithAPendingUpdateSendsItWithoutRetraining) {
  InProcessServer server({"r1"}, [](server::ServerConfig&) {});
  RobotConfig config = Robot("r1", server, WriteDataset(8));
  base::FakeClock clock;
  {
    // What a robot killed during its round-1 upload leaves: the update durable as pending
    // (here the initial model, sent whole).
    RobotState s;
    StatusOr<std::unique_ptr<models::Model>> model = models::MakeModel("wayfast-lite", 1);
    ASSERT_TRUE(model.ok());
    std::optional<tensor::ModelState> residual;
    StatusOr<std::string> blob = EncodeUpdate((*model)->ToModelState(), std::nullopt, 0,
                                              {"fp32", 0.01}, &residual);
    ASSERT_TRUE(blob.ok()) << blob.status();
    s.pending = PendingUpload{1, 6, std::vector<float>(65, 0.125f), *blob};
    ASSERT_TRUE(SaveRobotState(config.state_dir, s).ok());
  }
  ASSERT_TRUE(RunDaemon(config, &clock).ok());
  StatusOr<RobotState> state = LoadRobotState(config.state_dir);
  ASSERT_TRUE(state.ok()) << state.status();
  EXPECT_EQ(state->rounds_done, 1);
  EXPECT_EQ(state->base_round, 1);
  EXPECT_FALSE(state->pending);
  // The cluster model of a one-robot round is that robot's update: the pending one, the
  // initial model, not a retrained one. Exact: fp32 blobs and a mean over one robot.
  StatusOr<std::unique_ptr<models::Model>> initial = models::MakeModel("wayfast-lite", 1);
  ASSERT_TRUE(initial.ok());
  EXPECT_EQ(state->base->tensors, (*initial)->ToModelState().tensors);
}

TEST(RobotDaemon, UnreachableServerTrainsLocallyAndBacksOff) {
  InProcessServer server({"r1"}, [](server::ServerConfig&) {});
  RobotConfig config = Robot("r1", server, WriteDataset(8));
  config.server = "127.0.0.1:1";  // Nothing listens there: connections are refused.
  base::FakeClock clock;
  std::thread stopper = StopAfterSleeping(clock, seconds(20));
  EXPECT_TRUE(RunDaemon(config, &clock).ok());
  stopper.join();
  // The backoff (retry_policy.h: 1 s doubling, capped) took at least 20 s of fake time in
  // a few attempts, each after an epoch of local training, which the stop saves.
  EXPECT_GE(clock.total_slept(), seconds(20));
  StatusOr<RobotState> state = LoadRobotState(config.state_dir);
  ASSERT_TRUE(state.ok()) << state.status();
  EXPECT_EQ(state->rounds_done, 0);
}

TEST(RobotDaemon, RefusedUpdateIsDroppedAndRetriedAfterTheRefusalBackoff) {
  // A norm bound no model meets: every update is refused (REJECTED_UPDATE).
  InProcessServer server({"r1"}, [](server::ServerConfig& c) { c.max_model_l2_norm = 1e-3; });
  RobotConfig config = Robot("r1", server, WriteDataset(8));
  config.refused_retry_initial_s = 10;
  base::FakeClock clock;
  // The first refusal waits in [5, 10] s (RetryPolicy: jittered within [b/2, b]); the
  // throttle's sleeps add milliseconds. Stop during the second wait or later.
  std::thread stopper = StopAfterSleeping(clock, seconds(12));
  EXPECT_TRUE(RunDaemon(config, &clock).ok());
  stopper.join();
  StatusOr<RobotState> state = LoadRobotState(config.state_dir);
  ASSERT_TRUE(state.ok()) << state.status();
  EXPECT_EQ(state->rounds_done, 0);
  EXPECT_EQ(state->base_round, 0) << "after a refusal the next update goes out whole";
  // Reaching 12 s of waits took two refusals (the first waits at most 10 s). A wait on
  // the fake clock ends at once, so the stop may land after the next update was trained:
  // that one is pending for round 1, durably, as any update before its upload.
  if (state->pending) {
    EXPECT_EQ(state->pending->round, 1);
  }
  EXPECT_GE(clock.total_slept(), seconds(12));
}

TEST(RobotDaemon, JoinWaitsForAClusterThenInstallsItsModel) {
  InProcessServer server({"r1", "r2"}, [](server::ServerConfig&) {});
  const std::string data = WriteDataset(8);
  base::FakeClock clock;
  // r2 joins before any round closed: NOT_FOUND, it waits (fake time) and asks again.
  RobotConfig joiner = Robot("r2", server, data);
  joiner.join = true;
  std::promise<Status> joined;
  std::future<Status> join_done = joined.get_future();
  YieldingFakeClock join_clock;
  std::thread join_thread([&] { joined.set_value(RunDaemon(joiner, &join_clock)); });
  const RobotConfig member = Robot("r1", server, data);
  ASSERT_TRUE(RunDaemon(member, &clock).ok());
  ASSERT_EQ(join_done.wait_for(seconds(60)), std::future_status::ready);
  join_thread.join();
  ASSERT_TRUE(join_done.get().ok());
  StatusOr<RobotState> m = LoadRobotState(member.state_dir);
  StatusOr<RobotState> j = LoadRobotState(joiner.state_dir);
  ASSERT_TRUE(m.ok() && j.ok());
  EXPECT_EQ(j->rounds_done, 0);
  EXPECT_EQ(j->base_round, 0) << "a joiner took no part in the round: no delta base";
  ASSERT_TRUE(j->model && m->model);
  // Exact: both hold the decoded bytes of the same cluster model blob.
  EXPECT_EQ(j->model->tensors, m->model->tensors);
  EXPECT_GT(join_clock.total_slept(), std::chrono::nanoseconds(0)) << "it had to wait";
}

}  // namespace
}  // namespace fedec::robot
