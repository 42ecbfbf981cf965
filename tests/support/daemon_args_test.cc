#include "tests/support/daemon_args.h"

#include <chrono>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/child_process.h"

namespace fedec::testing {
namespace {

using ::testing::ElementsAre;
using ::testing::IsSupersetOf;

ServerFlags EveryServerFlag() {
  ServerFlags f;
  f.listen = "127.0.0.1:7000";
  f.state_dir = "/s";
  f.keys = "/k.toml";
  f.expected_robots = 9;
  f.min_robots = 3;
  f.min_pts = 2;
  f.embedding_dim = 4;
  f.round_deadline_s = 1.5;
  f.handshake_timeout_s = 1;
  f.io_timeout_s = 30;
  f.clustering = "dbscan";
  f.eps = "auto";
  f.metrics_listen = "";
  f.log_level = "info";
  return f;
}

RobotFlags EveryRobotFlag() {
  RobotFlags f;
  f.id = "robot-01";
  f.key_file = "/r.key";
  f.server = "127.0.0.1:7000";
  f.data = "/d";
  f.state_dir = "/s";
  f.embedder = "imagestats";
  f.codec = "fp16";
  f.log_level = "info";
  f.local_epochs = 2;
  f.batch = 16;
  f.init_seed = 7;
  f.rounds = 3;
  f.learning_rate = 0.001;
  f.val_fraction = 0.2;
  f.topk_density = 0.05;
  f.upload_mbps = 12;
  return f;
}

// The flags (the "--" words) of an argv.
std::vector<std::string> FlagNames(const std::vector<std::string>& argv) {
  std::vector<std::string> names;
  for (const std::string& a : argv) {
    if (a.rfind("--", 0) == 0) names.push_back(a);
  }
  return names;
}

// What `binary --help` prints.
std::string HelpOf(const std::string& binary) {
  ChildOptions options;
  options.argv = {binary, "--help"};
  options.stdout_to = ChildOutput::Capture();
  options.stderr_to = ChildOutput::LikeStdout();
  StatusOr<ChildProcess> child = ChildProcess::Start(std::move(options));
  EXPECT_TRUE(child.ok()) << child.status();
  if (!child.ok()) return "";
  EXPECT_TRUE(child->WaitForSuccess(std::chrono::milliseconds(20000)).ok());
  return child->captured_stdout();
}

TEST(ServerArgv, WritesSetFieldsAsFlagValuePairsAndLeavesOutTheUnset) {
  ServerFlags f;
  f.listen = "127.0.0.1:7000";
  f.state_dir = "/s";
  f.keys = "/k.toml";
  f.round_deadline_s = 0.25;
  f.extra = {"--clustering", "none"};
  EXPECT_THAT(ServerArgv(f),
              ElementsAre("--listen", "127.0.0.1:7000", "--state-dir", "/s", "--keys", "/k.toml",
                          "--model", "badgr-lite", "--round-deadline-s", "0.25", "--clustering",
                          "none"));
}

TEST(ServerArgv, AnEmptyMetricsListenIsKeptBecauseItTurnsTheEndpointOff) {
  ServerFlags f;
  f.model = "";
  f.metrics_listen = "";
  EXPECT_THAT(ServerArgv(f), ElementsAre("--metrics-listen", ""));
}

TEST(RobotArgv, AJoiningRobotGetsJoinAndNoRounds) {
  RobotFlags f = EveryRobotFlag();
  f.join = true;
  const std::vector<std::string> argv = RobotArgv(f);
  EXPECT_THAT(FlagNames(argv), ::testing::Contains("--join"));
  EXPECT_THAT(FlagNames(argv), ::testing::Not(::testing::Contains("--rounds")));
  f.join = false;
  EXPECT_THAT(FlagNames(RobotArgv(f)), ::testing::Not(::testing::Contains("--join")));
}

TEST(RobotArgv, DoublesTravelAsTheirShortestExactText) {
  RobotFlags f;
  f.learning_rate = 0.1 + 0.2;  // Not 0.3: the text must parse back to the same double.
  const std::vector<std::string> argv = RobotArgv(f);
  ASSERT_EQ(argv.size(), 4u);
  EXPECT_EQ(argv[2], "--learning-rate");
  EXPECT_EQ(std::stod(argv[3]), 0.1 + 0.2);  // Exact on purpose: a round trip, no arithmetic.
}

// Every flag the builders can write is one the real daemons document in --help: a flag
// renamed in server/ or robot/ fails here, not in a distant integration test.
TEST(DaemonArgs, EveryFlagWrittenIsInTheDaemonsHelp) {
  const std::string server_help = HelpOf(FEDEC_BINARY_DIR "/server/fedec-server");
  for (const std::string& flag : FlagNames(ServerArgv(EveryServerFlag()))) {
    EXPECT_NE(server_help.find(flag), std::string::npos) << "fedec-server --help lacks " << flag;
  }
  RobotFlags join = EveryRobotFlag();
  join.join = true;
  const std::string robot_help = HelpOf(FEDEC_BINARY_DIR "/robot/fedec-robot");
  std::vector<std::string> robot_flags = FlagNames(RobotArgv(EveryRobotFlag()));
  robot_flags.push_back("--join");
  EXPECT_THAT(robot_flags, IsSupersetOf({"--id", "--rounds", "--upload-mbps"}));
  for (const std::string& flag : robot_flags) {
    EXPECT_NE(robot_help.find(flag), std::string::npos) << "fedec-robot --help lacks " << flag;
  }
}

}  // namespace
}  // namespace fedec::testing
