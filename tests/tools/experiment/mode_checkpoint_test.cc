// Mode checkpoints: what is saved reads back exactly, a checkpoint of other options is
// refused by name, a damaged one is an error naming the file, and CheckpointedMode trains
// only what it cannot resume.
#include "tools/experiment/mode_checkpoint.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/base/files.h"
#include "gtest/gtest.h"

namespace fedec::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

tensor::ModelState SmallModel(float scale) {
  tensor::ModelState state;
  state.tensors.push_back({"fc.weight", {2, 3}, {scale, -1.5f, 0.1f, 1e-30f, 3.25f, -0.0f}, true});
  state.tensors.push_back({"bn.running_var", {2}, {1.0f / 3.0f, 7.0f}, false});
  return state;
}

ModeCheckpoint Sample() {
  ModeCheckpoint c;
  c.outcome.name = "fedec";
  c.outcome.epochs_per_round = 5;
  c.outcome.epochs_total = 10;
  // Values whose decimal text is long: the JSON must carry every bit.
  c.outcome.val_loss = {{0.1, 1.0 / 3.0}, {2.0 / 7.0, 1e-300}};
  c.outcome.upload_bytes = {123456789012ULL, 7};
  c.outcome.download_bytes = {5, 6};
  c.outcome.first_round_bytes = {1, 2};
  c.outcome.clusters = {-1, 0};
  c.outcome.seconds = 1234.5678;
  c.models = {SmallModel(0.5f), SmallModel(-2.0f)};
  c.join_models = {SmallModel(9.0f), std::nullopt};
  c.join_clusters = {0, -1};
  return c;
}

class ModeCheckpointTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("fedec-checkpoint-test-" + std::to_string(::getpid())))
               .string();
    fs::remove_all(dir_);
    options_.data_dir = "/fleet";
    options_.out_dir = dir_;
    options_.rounds = 30;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Folder() const { return dir_ + "/checkpoints/fedec"; }

  std::string dir_;
  ExperimentOptions options_;
};

TEST_F(ModeCheckpointTest, SavedCheckpointReadsBackExactly) {
  const ModeCheckpoint saved = Sample();
  ASSERT_TRUE(SaveModeCheckpoint(Folder(), TrainingFingerprint(options_), saved).ok());
  StatusOr<std::optional<ModeCheckpoint>> read =
      LoadModeCheckpoint(Folder(), TrainingFingerprint(options_));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_TRUE(read->has_value());
  const ModeCheckpoint& c = **read;
  EXPECT_EQ(c.outcome.name, "fedec");
  EXPECT_EQ(c.outcome.epochs_per_round, 5);
  EXPECT_EQ(c.outcome.epochs_total, 10);
  // Exact: nlohmann::json writes the shortest text that reads back to the same double,
  // and the blob files store fp32 values as their bytes.
  EXPECT_EQ(c.outcome.val_loss, saved.outcome.val_loss);
  EXPECT_EQ(c.outcome.seconds, saved.outcome.seconds);
  EXPECT_EQ(c.outcome.upload_bytes, saved.outcome.upload_bytes);
  EXPECT_EQ(c.outcome.download_bytes, saved.outcome.download_bytes);
  EXPECT_EQ(c.outcome.first_round_bytes, saved.outcome.first_round_bytes);
  EXPECT_EQ(c.outcome.clusters, saved.outcome.clusters);
  EXPECT_EQ(c.models, saved.models);
  EXPECT_EQ(c.join_models, saved.join_models);
  EXPECT_EQ(c.join_clusters, saved.join_clusters);
}

TEST_F(ModeCheckpointTest, NoFolderIsNoCheckpoint) {
  StatusOr<std::optional<ModeCheckpoint>> read =
      LoadModeCheckpoint(Folder(), TrainingFingerprint(options_));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_FALSE(read->has_value());
}

TEST_F(ModeCheckpointTest, AFolderLeftHalfWrittenIsNotReadAndTheNextSaveReplacesIt) {
  base::MakeDirectories(Folder() + ".partial").IgnoreError();
  std::ofstream(Folder() + ".partial/checkpoint.json") << "{trunc";
  StatusOr<std::optional<ModeCheckpoint>> read =
      LoadModeCheckpoint(Folder(), TrainingFingerprint(options_));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_FALSE(read->has_value());
  ASSERT_TRUE(SaveModeCheckpoint(Folder(), TrainingFingerprint(options_), Sample()).ok());
  EXPECT_FALSE(fs::exists(Folder() + ".partial"));
  read = LoadModeCheckpoint(Folder(), TrainingFingerprint(options_));
  ASSERT_TRUE(read.ok() && read->has_value()) << read.status().ToString();
}

TEST_F(ModeCheckpointTest, ACheckpointOfOtherOptionsIsRefusedNamingTheOption) {
  ASSERT_TRUE(SaveModeCheckpoint(Folder(), TrainingFingerprint(options_), Sample()).ok());
  ExperimentOptions other = options_;
  other.rounds = 10;
  StatusOr<std::optional<ModeCheckpoint>> read =
      LoadModeCheckpoint(Folder(), TrainingFingerprint(other));
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(read.status().message().find("rounds = 30"), std::string::npos)
      << read.status().ToString();
  EXPECT_NE(read.status().message().find("rounds = 10"), std::string::npos);
  // Threads and output paths are not training options.
  other = options_;
  other.out_dir = "/elsewhere";
  other.work_dir = "/dev/shm/x";
  EXPECT_EQ(TrainingFingerprint(other), TrainingFingerprint(options_));
}

TEST_F(ModeCheckpointTest, DamagedCheckpointsAreErrorsNamingTheFile) {
  struct Case {
    const char* name;
    std::function<void(const std::string& folder)> damage;
    const char* names;  // A part of the error message.
  };
  auto rewrite_json = [](const std::string& folder, const std::function<void(json&)>& edit) {
    json j = json::parse(*base::ReadFile(folder + "/checkpoint.json"));
    edit(j);
    std::ofstream(folder + "/checkpoint.json", std::ios::trunc) << j.dump();
  };
  const std::vector<Case> cases = {
      {"not json", [](const std::string& f) { std::ofstream(f + "/checkpoint.json") << "{x"; },
       "checkpoint.json"},
      {"another format",
       [&](const std::string& f) { rewrite_json(f, [](json& j) { j["format"] = "other/9"; }); },
       "checkpoint.json"},
      {"no outcome",
       [&](const std::string& f) { rewrite_json(f, [](json& j) { j.erase("outcome"); }); },
       "checkpoint.json"},
      {"losses of the wrong type",
       [&](const std::string& f) {
         rewrite_json(f, [](json& j) { j["outcome"]["val_loss"] = "high"; });
       },
       "checkpoint.json"},
      {"no rounds",
       [&](const std::string& f) {
         rewrite_json(f, [](json& j) { j["outcome"]["val_loss"] = json::array(); });
       },
       "no rounds"},
      {"a model file missing", [](const std::string& f) { fs::remove(f + "/model-001.blob"); },
       "model-001.blob"},
      {"a join model truncated",
       [](const std::string& f) { fs::resize_file(f + "/join-000.blob", 10); }, "join-000.blob"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ASSERT_TRUE(SaveModeCheckpoint(Folder(), TrainingFingerprint(options_), Sample()).ok());
    c.damage(Folder());
    StatusOr<std::optional<ModeCheckpoint>> read =
        LoadModeCheckpoint(Folder(), TrainingFingerprint(options_));
    ASSERT_FALSE(read.ok());
    EXPECT_NE(read.status().ToString().find(c.names), std::string::npos)
        << read.status().ToString();
  }
}

TEST_F(ModeCheckpointTest, CheckpointedModeTrainsOnlyWhatItCannotResume) {
  int trained = 0;
  auto train = [&]() -> StatusOr<ModeCheckpoint> {
    ++trained;
    return Sample();
  };
  ASSERT_TRUE(CheckpointedMode(options_, "fedec", train).ok());  // Trains and saves.
  EXPECT_EQ(trained, 1);
  ASSERT_TRUE(CheckpointedMode(options_, "fedec", train).ok());  // No --resume: trains again.
  EXPECT_EQ(trained, 2);
  options_.resume = true;
  std::vector<std::string> lines;
  options_.progress = [&](const std::string& line) { lines.push_back(line); };
  StatusOr<ModeCheckpoint> resumed = CheckpointedMode(options_, "fedec", train);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  EXPECT_EQ(trained, 2);
  EXPECT_EQ(resumed->models, Sample().models);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("[resume] fedec"), std::string::npos) << lines[0];
  ASSERT_TRUE(CheckpointedMode(options_, "local", train).ok());  // Nothing saved: trains.
  EXPECT_EQ(trained, 3);
  // A failed training saves nothing, and the error is the training's.
  auto fail = []() -> StatusOr<ModeCheckpoint> { return InternalError("diverged at round 3"); };
  StatusOr<ModeCheckpoint> failed = CheckpointedMode(options_, "cfl", fail);
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.status().message().find("round 3"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ + "/checkpoints/cfl"));
}

}  // namespace
}  // namespace fedec::experiment
