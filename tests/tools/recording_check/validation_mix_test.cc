// ValidationMix: the mixed folder a federation on imported labels trains on carries the
// truth's labels on exactly the rows the experiment (and fedec-robot) validate on, when
// it splits the mixed folder itself, and the import's labels on every other row.
#include "tools/recording_check/validation_mix.h"

#include <cstdlib>
#include <memory>

#include "common/data/dataset.h"
#include "common/data/dataset_writer.h"
#include "common/data/split.h"
#include "gtest/gtest.h"
#include "opencv2/core.hpp"
#include "tools/experiment/robot_data.h"

namespace fedec::recording_check {
namespace {

std::string TempDir() {
  std::string pattern = ::testing::TempDir() + "fedec_mix_XXXXXX";
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  return pattern;
}

// `rows` samples whose mu and nu are `label` on a path square; colour encodes the row.
std::unique_ptr<data::Dataset> Folder(const std::string& dir, int rows, uint8_t label) {
  auto writer = data::DatasetWriter::Create(dir);
  EXPECT_TRUE(writer.ok()) << writer.status();
  for (int i = 0; i < rows; ++i) {
    data::Sample s;
    s.color = cv::Mat(8, 8, CV_8UC3, cv::Scalar(i, 2 * i, 3 * i));
    s.depth = cv::Mat(8, 8, CV_16UC1, cv::Scalar(1000 + i));
    s.path = cv::Mat::zeros(8, 8, CV_8UC1);
    s.path(cv::Rect(2, 4, 4, 4)).setTo(255);
    s.mu = cv::Mat::zeros(8, 8, CV_8UC1);
    s.mu.setTo(label, s.path);
    s.nu = s.mu.clone();
    EXPECT_TRUE((*writer)->Append(s).ok());
  }
  EXPECT_TRUE((*writer)->Finish().ok());
  auto opened = data::Dataset::Open(dir);
  EXPECT_TRUE(opened.ok()) << opened.status();
  return std::move(opened).value();
}

TEST(ValidationMix, TheMixedFoldersOwnSplitValidatesOnTheTruth) {
  const std::string dir = TempDir();
  constexpr int kRows = 40;
  auto truth = Folder(dir + "/truth", kRows, 200);
  auto imported = Folder(dir + "/imported", kRows, 100);
  StatusOr<MixReport> report =
      WriteValidationMix(*truth, *imported, experiment::kRobotValFraction,
                         experiment::kRobotSplitSeed, dir + "/mixed");
  ASSERT_TRUE(report.ok()) << report.status();
  auto mixed = data::Dataset::Open(dir + "/mixed");
  ASSERT_TRUE(mixed.ok()) << mixed.status();
  ASSERT_EQ((*mixed)->size(), size_t{kRows});
  // The split the experiment makes of the mixed folder, by its own colour paths.
  const data::SplitIndices split = data::SplitDataset(
      **mixed, experiment::kRobotValFraction, experiment::kRobotSplitSeed);
  EXPECT_EQ(split.validation.size(), report->validation_rows);
  EXPECT_EQ(split.train.size(), report->train_rows);
  EXPECT_EQ(split.validation, report->validation_indices);
  ASSERT_GT(split.validation.size(), 0u);
  ASSERT_GT(split.train.size(), 0u);
  auto label_of = [&](size_t row) {
    StatusOr<data::Sample> s = (*mixed)->Get(row);
    EXPECT_TRUE(s.ok()) << s.status();
    StatusOr<data::Sample> t = truth->Get(row);
    EXPECT_TRUE(t.ok()) << t.status();
    // Images come through unchanged (lossless PNG of 8-bit pixels, so the norm of the
    // difference is an exact integer): the row is the same frame.
    EXPECT_EQ(cv::norm(s->color, t->color, cv::NORM_INF), 0) << "row " << row;
    EXPECT_EQ(cv::countNonZero(s->path), 16) << "row " << row;
    return s->mu.at<uint8_t>(5, 3);
  };
  for (size_t row : split.validation) EXPECT_EQ(label_of(row), 200) << "validation row " << row;
  for (size_t row : split.train) EXPECT_EQ(label_of(row), 100) << "training row " << row;
}

TEST(ValidationMix, FoldersOfDifferentFramesAreRefused) {
  const std::string dir = TempDir();
  auto truth = Folder(dir + "/truth", 10, 200);
  auto imported = Folder(dir + "/imported", 9, 100);
  StatusOr<MixReport> report = WriteValidationMix(*truth, *imported, 0.2, 7, dir + "/mixed");
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.status().ToString().find("has 10 rows"), std::string::npos) << report.status();
}

}  // namespace
}  // namespace fedec::recording_check
