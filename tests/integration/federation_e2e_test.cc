// The Fed-EC federation end to end: real fedec-server and fedec-robot processes on
// loopback, on a small synthetic fleet written by `fedec synth`, keys by `fedec keygen`.
#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "common/base/files.h"
#include "fmt/format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "tests/support/daemon_args.h"
#include "tests/support/daemon_process.h"

namespace fedec::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using std::chrono::milliseconds;

const std::string kBin = FEDEC_BINARY_DIR;
const std::string kFedec = kBin + "/tools/fedec/fedec";
const std::string kServer = kBin + "/server/fedec-server";
const std::string kRobot = kBin + "/robot/fedec-robot";
constexpr auto kLongWait = milliseconds(240000);

// One fleet (6 robots in 3 environments + 1 that joins later), written once per binary.
class FederationE2eTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fleet_dir_ = new std::string(*MakeTempDir("fedec_e2e_fleet"));
    std::string synth = fmt::format(
        "{} synth --out {}/fleet --robots 6 --new-robots 1 --samples-min 40 --samples-max 48 "
        "--seed 11 > {}/synth.log 2>&1", kFedec, *fleet_dir_, *fleet_dir_);
    ASSERT_EQ(std::system(synth.c_str()), 0) << synth;
    nlohmann::json fleet =
        nlohmann::json::parse(*base::ReadFile(*fleet_dir_ + "/fleet/fleet.json"));
    environments_ = new std::map<std::string, std::string>();
    for (const auto& r : fleet["robots"]) (*environments_)[r["id"]] = r["environment"];
  }
  static void TearDownTestSuite() { RemoveTree(*fleet_dir_); }

  void SetUp() override {
    dir_ = *MakeTempDir("fedec_e2e");
    port_ = *PickFreeLoopbackPort();
    for (const auto& [robot, env] : *environments_) {
      std::string keygen = fmt::format("{} keygen --robot {} --server-keys {}/keys.toml --out {}/{}.key > /dev/null",
                                       kFedec, robot, dir_, dir_, robot);
      ASSERT_EQ(std::system(keygen.c_str()), 0);
    }
  }
  void TearDown() override { RemoveTree(dir_); }

  StatusOr<DaemonProcess> StartServer(int expected, int quorum, int deadline_s) {
    ServerFlags f;
    f.listen = fmt::format("127.0.0.1:{}", port_);
    f.state_dir = dir_ + "/server";
    f.keys = dir_ + "/keys.toml";
    f.expected_robots = expected;
    f.min_robots = quorum;
    f.round_deadline_s = deadline_s;
    return DaemonProcess::Start("server", kServer, ServerArgv(f), dir_);
  }
  StatusOr<DaemonProcess> StartRobot(const std::string& robot, std::vector<std::string> extra) {
    RobotFlags f;
    f.id = robot;
    f.key_file = dir_ + "/" + robot + ".key";
    f.server = fmt::format("127.0.0.1:{}", port_);
    f.data = *fleet_dir_ + "/fleet/" + robot;
    f.state_dir = dir_ + "/" + robot;
    f.local_epochs = 1;
    f.batch = 16;
    f.extra = std::move(extra);
    return DaemonProcess::Start(robot, kRobot, RobotArgv(f), dir_);
  }
  static void ExpectCleanExit(DaemonProcess& p) {
    StatusOr<int> status = p.WaitForExit(kLongWait);
    ASSERT_TRUE(status.ok()) << status.status() << p.LogTail();
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << p.LogTail();
  }
  nlohmann::json ServerStatus() {
    auto key = proto::ReadRobotKeyFile(dir_ + "/robot-01.key");
    auto session = proto::ClientSession::Connect(base::HostPort{"127.0.0.1", port_},
                                                 key->robot_id, key->key);
    EXPECT_TRUE(session.ok()) << session.status();
    if (!session.ok()) return {};
    EXPECT_TRUE(session->Send(proto::StatusRequest{}).ok());
    auto reply = session->Receive();
    EXPECT_TRUE(reply.ok() && std::holds_alternative<proto::StatusReply>(*reply));
    return nlohmann::json::parse(std::get<proto::StatusReply>(*reply).json);
  }
  std::vector<std::string> FirstSix() const {
    std::vector<std::string> robots;
    for (const auto& [robot, env] : *environments_) {
      if (robots.size() < 6) robots.push_back(robot);
    }
    return robots;
  }

  static std::string* fleet_dir_;
  static std::map<std::string, std::string>* environments_;
  std::string dir_;
  uint16_t port_ = 0;
};
std::string* FederationE2eTest::fleet_dir_ = nullptr;
std::map<std::string, std::string>* FederationE2eTest::environments_ = nullptr;

TEST_F(FederationE2eTest, SixRobotsTwoRoundsClusterByEnvironmentAndALateRobotJoins) {
  StatusOr<DaemonProcess> server = StartServer(6, 2, 120);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(30000)).ok()) << server->LogTail();
  std::vector<DaemonProcess> robots;
  for (const std::string& robot : FirstSix()) {
    StatusOr<DaemonProcess> p = StartRobot(robot, {"--rounds", "2"});
    ASSERT_TRUE(p.ok());
    robots.push_back(std::move(*p));
  }
  for (auto& r : robots) ExpectCleanExit(r);
  nlohmann::json status = ServerStatus();
  EXPECT_EQ(status["latest_closed_round"], 2) << server->LogTail();
  // Clusters equal environments: same environment <=> same cluster, nobody noise.
  std::map<std::string, int> cluster;
  for (const auto& r : status["robots"]) {
    ASSERT_FALSE(r["cluster"].is_null()) << r.dump() << server->LogTail();
    cluster[r["id"]] = r["cluster"];
  }
  for (const auto& [a, ca] : cluster) {
    for (const auto& [b, cb] : cluster) {
      EXPECT_EQ(ca == cb, (*environments_)[a] == (*environments_)[b]) << a << " " << b;
    }
  }
  // The seventh robot joins: it gets its environment's cluster model, no training.
  StatusOr<DaemonProcess> joiner = StartRobot("robot-07", {"--join"});
  ASSERT_TRUE(joiner.ok());
  ExpectCleanExit(*joiner);
  std::string log = joiner->LogTail(100000);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("installed the model of cluster (\\d+)"))) << log;
  int joined = std::stoi(m[1]);
  for (const auto& [robot, c] : cluster) {
    if ((*environments_)[robot] == (*environments_)["robot-07"]) {
      EXPECT_EQ(joined, c) << robot;
    }
  }
  EXPECT_THAT(log, Not(HasSubstr("trained")));
}

TEST_F(FederationE2eTest, ServerKilledMidRoundResumesWithEveryAcknowledgedUpload) {
  std::vector<std::string> six = FirstSix();
  StatusOr<DaemonProcess> server = StartServer(6, 6, 600);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(30000)).ok()) << server->LogTail();
  std::vector<DaemonProcess> robots;
  for (int i = 0; i < 3; ++i) robots.push_back(std::move(*StartRobot(six[i], {"--rounds", "1"})));
  // Wait until the three uploads are acknowledged (the status counts committed uploads).
  for (int tries = 0; tries < 2400 && ServerStatus()["uploads_in_round"] != 3; ++tries) {
    std::this_thread::sleep_for(milliseconds(100));
  }
  ASSERT_EQ(ServerStatus()["uploads_in_round"], 3) << server->LogTail();
  server->Signal(SIGKILL);
  ASSERT_TRUE(server->WaitForExit(milliseconds(10000)).ok());
  StatusOr<DaemonProcess> restarted = StartServer(6, 6, 600);
  ASSERT_TRUE(restarted.ok());
  ASSERT_TRUE(restarted->WaitForNotify("READY=1", milliseconds(30000)).ok())
      << restarted->LogTail();
  EXPECT_EQ(ServerStatus()["uploads_in_round"], 3) << "acknowledged uploads survive";
  for (int i = 3; i < 6; ++i) robots.push_back(std::move(*StartRobot(six[i], {"--rounds", "1"})));
  for (auto& r : robots) ExpectCleanExit(r);
  nlohmann::json status = ServerStatus();
  EXPECT_EQ(status["latest_closed_round"], 1) << restarted->LogTail();
  EXPECT_EQ(status["robots"].size(), 6u);
}

TEST_F(FederationE2eTest, RobotKilledMidUploadResumesReSendingAtMostOneChunk) {
  std::vector<std::string> six = FirstSix();
  StatusOr<DaemonProcess> server = StartServer(2, 2, 600);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(30000)).ok()) << server->LogTail();
  // 0.4 Mbit/s: a ~0.4 MB update takes ~8 s, long enough to be killed in the middle.
  std::vector<std::string> slow = {"--rounds", "1", "--upload-mbps", "0.4", "--chunk-kib", "16"};
  StatusOr<DaemonProcess> victim = StartRobot(six[0], slow);
  ASSERT_TRUE(victim.ok());
  for (int tries = 0; tries < 2400; ++tries) {
    nlohmann::json status = ServerStatus();
    bool halfway = false;
    for (const auto& r : status["robots"]) halfway |= r["bytes_received"].get<int64_t>() > 100000;
    if (halfway) break;
    std::this_thread::sleep_for(milliseconds(100));
  }
  victim->Signal(SIGKILL);
  ASSERT_TRUE(victim->WaitForExit(milliseconds(10000)).ok());
  StatusOr<DaemonProcess> again = StartRobot(six[0], {"--rounds", "1", "--chunk-kib", "16"});
  StatusOr<DaemonProcess> other = StartRobot(six[1], {"--rounds", "1"});
  ASSERT_TRUE(again.ok() && other.ok());
  ExpectCleanExit(*again);
  ExpectCleanExit(*other);
  // Both runs log to the same file: look at the restarted one only.
  std::string whole = again->LogTail(100000);
  std::string log = whole.substr(whole.rfind("started:"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("uploaded (\\d+) bytes .* resumed at byte (\\d+)")))
      << log;
  const int64_t total = std::stoll(m[1]), resumed = std::stoll(m[2]);
  EXPECT_GT(resumed, 100000 - 16 * 1024) << "resumes from the last acknowledged chunk";
  EXPECT_LT(resumed, total);
  EXPECT_THAT(log, Not(HasSubstr("trained"))) << "the pending update is sent, not retrained";
  EXPECT_EQ(ServerStatus()["latest_closed_round"], 1);
}

TEST_F(FederationE2eTest, RoundClosesAtItsDeadlineWithoutARobotKilledMidUpload) {
  std::vector<std::string> six = FirstSix();
  StatusOr<DaemonProcess> server = StartServer(3, 2, 8);
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->WaitForNotify("READY=1", milliseconds(30000)).ok()) << server->LogTail();
  StatusOr<DaemonProcess> victim =
      StartRobot(six[0], {"--rounds", "1", "--upload-mbps", "0.2", "--chunk-kib", "16"});
  ASSERT_TRUE(victim.ok());
  bool started = false;
  for (int tries = 0; tries < 600 && !started; ++tries) {
    std::this_thread::sleep_for(milliseconds(100));
    nlohmann::json status = ServerStatus();  // Kept alive: the loop refers into it.
    for (const auto& r : status["robots"]) started |= r["bytes_received"].get<int64_t>() > 0;
  }
  ASSERT_TRUE(started) << server->LogTail() << victim->LogTail();
  victim->Signal(SIGKILL);
  ASSERT_TRUE(victim->WaitForExit(milliseconds(10000)).ok());
  std::vector<DaemonProcess> others;
  for (int i = 1; i < 3; ++i) others.push_back(std::move(*StartRobot(six[i], {"--rounds", "1"})));
  for (auto& r : others) ExpectCleanExit(r);  // They get their models at the deadline.
  nlohmann::json status = ServerStatus();
  EXPECT_EQ(status["latest_closed_round"], 1) << server->LogTail();
  for (const auto& r : status["robots"]) {
    if (r["id"] == six[0]) {
      EXPECT_TRUE(r["cluster"].is_null()) << "not aggregated";
    }
  }
  EXPECT_THAT(server->LogTail(100000), HasSubstr("closing (deadline_quorum): 2 uploads"));
}

}  // namespace
}  // namespace fedec::testing
