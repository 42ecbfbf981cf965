#include "robot/robot_state.h"

#include <filesystem>
#include <fstream>

#include "common/base/files.h"
#include "gtest/gtest.h"

namespace fedec::robot {
namespace {

std::string TempDir() {
  std::string pattern = ::testing::TempDir() + "fedec_robot_state_XXXXXX";
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  return pattern;
}

tensor::ModelState SmallModel(float offset) {
  tensor::ModelState m;
  m.tensors.push_back({"conv.weight", {2, 3}, {0.5f + offset, -1, 2, 3, 4, 5}, true});
  m.tensors.push_back({"bn.running_mean", {2}, {0.25f, offset}, false});
  return m;
}

RobotState FullState() {
  RobotState s;
  s.last_closed_round = 7;
  s.base_round = 6;
  s.rounds_done = 5;
  s.model = SmallModel(1);
  s.base = SmallModel(2);
  s.residual = SmallModel(3);
  s.pending = PendingUpload{8, 123, {0.5f, -0.25f, 1.0f}, std::string("blob\0bytes", 10)};
  return s;
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(RobotState, EmptyDirectoryIsAFreshRobot) {
  StatusOr<RobotState> s = LoadRobotState(TempDir());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->last_closed_round, 0);
  EXPECT_EQ(s->rounds_done, 0);
  EXPECT_FALSE(s->model || s->base || s->residual || s->pending);
}

TEST(RobotState, SaveThenLoadKeepsEveryPartBitForBit) {
  const std::string dir = TempDir();
  const RobotState want = FullState();
  ASSERT_TRUE(SaveRobotState(dir, want).ok());
  StatusOr<RobotState> got = LoadRobotState(dir);
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->last_closed_round, 7);
  EXPECT_EQ(got->base_round, 6);
  EXPECT_EQ(got->rounds_done, 5);
  // Exact: the blobs are lossless fp32 and the JSON round-trips floats (nlohmann prints
  // the shortest representation that reads back to the same float).
  EXPECT_EQ(got->model->tensors, want.model->tensors);
  EXPECT_EQ(got->base->tensors, want.base->tensors);
  EXPECT_EQ(got->residual->tensors, want.residual->tensors);
  ASSERT_TRUE(got->pending);
  EXPECT_EQ(got->pending->round, 8);
  EXPECT_EQ(got->pending->num_samples, 123);
  EXPECT_EQ(got->pending->embedding, want.pending->embedding);
  EXPECT_EQ(got->pending->blob, want.pending->blob);
}

TEST(RobotState, KeyFilesAndPendingUpdateArePrivate) {
  const std::string dir = TempDir();
  ASSERT_TRUE(SaveRobotState(dir, FullState()).ok());
  for (const char* f : {"state.json", "pending.blob"}) {
    const auto perms = std::filesystem::status(dir + "/" + f).permissions();
    EXPECT_EQ(perms & (std::filesystem::perms::group_all | std::filesystem::perms::others_all),
              std::filesystem::perms::none)
        << f;
  }
}

TEST(RobotState, ClearedPendingIsForgottenAndAStalePendingBlobIgnored) {
  const std::string dir = TempDir();
  RobotState s = FullState();
  ASSERT_TRUE(SaveRobotState(dir, s).ok());
  s.pending.reset();  // The upload was acknowledged: its record goes, the blob may stay.
  ASSERT_TRUE(SaveRobotState(dir, s).ok());
  ASSERT_TRUE(base::PathExists(dir + "/pending.blob"));
  StatusOr<RobotState> got = LoadRobotState(dir);
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_FALSE(got->pending);
}

TEST(RobotState, CorruptStateNamesTheFile) {
  const std::string dir = TempDir();
  WriteText(dir + "/state.json", "{not json");
  StatusOr<RobotState> got = LoadRobotState(dir);
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(got.status().message().find(dir + "/state.json"), std::string::npos)
      << got.status();
}

TEST(RobotState, MissingFieldIsDataLossNamingTheFile) {
  const std::string dir = TempDir();
  WriteText(dir + "/state.json", R"({"last_closed_round": 1, "rounds_done": 1})");
  StatusOr<RobotState> got = LoadRobotState(dir);
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(got.status().message().find("state.json"), std::string::npos) << got.status();
}

TEST(RobotState, PendingRecordWithoutItsBlobIsAnError) {
  const std::string dir = TempDir();
  WriteText(dir + "/state.json",
            R"({"last_closed_round": 1, "base_round": 0, "rounds_done": 1,)"
            R"( "pending": {"round": 2, "num_samples": 3, "embedding": [0.5]}})");
  StatusOr<RobotState> got = LoadRobotState(dir);
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("pending.blob"), std::string::npos) << got.status();
}

TEST(RobotState, CorruptModelBlobIsAnErrorNotAFreshModel) {
  const std::string dir = TempDir();
  ASSERT_TRUE(SaveRobotState(dir, FullState()).ok());
  WriteText(dir + "/model.blob", "garbage");
  StatusOr<RobotState> got = LoadRobotState(dir);
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("model.blob"), std::string::npos) << got.status();
}

}  // namespace
}  // namespace fedec::robot
