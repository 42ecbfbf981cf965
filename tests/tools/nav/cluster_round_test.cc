#include "tools/nav/cluster_round.h"

#include <filesystem>

#include "common/models/model.h"
#include "tools/sim/robot_data.h"
#include "gtest/gtest.h"
#include "proto_bin/message.h"
#include "tests/tools/nav/generated_frames.h"

namespace fedec::nav {
namespace {

using Frames = testing::GeneratedFrames;

std::string FreshDir(const std::string& name) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(RunClusterRound, MembersOfACloseGroupHoldOneAverageAndANoiseMemberKeepsItsOwn) {
  StatusOr<models::PresetInfo> preset = models::FindPreset("wayfast-lite");
  ASSERT_TRUE(preset.ok());
  StatusOr<std::unique_ptr<models::Model>> initial = models::MakeModel("wayfast-lite", 1);
  ASSERT_TRUE(initial.ok());
  const tensor::ModelState start = (*initial)->ToModelState();
  const Frames forest_a(sim::Environment::kForest, 1, 3), forest_b(sim::Environment::kForest, 2, 5);
  const Frames parking(sim::Environment::kParking, 3, 3);
  // Embeddings chosen by hand: the two forest robots 0.01 apart, the parking robot far.
  std::vector<RoundMember> members = {{"robot-01", &forest_a, {1.0f, 1.0f}, start},
                                      {"robot-04", &forest_b, {1.01f, 1.0f}, start},
                                      {"robot-03", &parking, {5.0f, 5.0f}, start}};
  ClusterRoundOptions options;
  options.train.epochs = 1;
  options.train.batch_size = 4;
  options.eps = "0.5";
  options.min_pts = 2;
  options.state_dir = FreshDir("cluster_round_test");
  StatusOr<ClusterRoundResult> r = RunClusterRound(*preset, options, &members);
  std::filesystem::remove_all(options.state_dir);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->clusters.size(), 3u);
  EXPECT_NE(r->clusters[0], proto::kNoiseCluster);
  EXPECT_EQ(r->clusters[0], r->clusters[1]);
  EXPECT_EQ(r->clusters[2], proto::kNoiseCluster);
  // The forest pair holds the server's one average; the parking robot its own update.
  EXPECT_EQ(members[0].model, members[1].model);
  EXPECT_NE(members[0].model, start);
  EXPECT_NE(members[2].model, start);
  EXPECT_NE(members[2].model, members[0].model);
  for (double loss : r->train_loss) EXPECT_TRUE(std::isfinite(loss));
  for (uint64_t bytes : r->upload_bytes) EXPECT_GT(bytes, 0u);
}

TEST(RunClusterRound, AnUpdateOfTheWrongLayoutIsRefusedAndNamed) {
  StatusOr<models::PresetInfo> preset = models::FindPreset("wayfast-lite");
  ASSERT_TRUE(preset.ok());
  StatusOr<std::unique_ptr<models::Model>> w = models::MakeModel("wayfast-lite", 1);
  StatusOr<std::unique_ptr<models::Model>> b = models::MakeModel("badgr-lite", 1);
  ASSERT_TRUE(w.ok() && b.ok());
  const Frames frames(sim::Environment::kForest, 1, 2);
  std::vector<RoundMember> members = {{"robot-01", &frames, {1.0f}, (*w)->ToModelState()},
                                      {"robot-02", &frames, {1.0f}, (*b)->ToModelState()}};
  ClusterRoundOptions options;
  options.train.batch_size = 2;
  options.state_dir = FreshDir("cluster_round_layout_test");
  StatusOr<ClusterRoundResult> r = RunClusterRound(*preset, options, &members);
  std::filesystem::remove_all(options.state_dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("robot-02"), std::string::npos) << r.status();
}

}  // namespace
}  // namespace fedec::nav
