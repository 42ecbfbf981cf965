#include "common/data/dataset.h"

#include <filesystem>
#include <fstream>
#include <functional>

#include "common/base/files.h"
#include "common/data/dataset_writer.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tests/common/data/test_samples.h"

namespace fedec::data {
namespace {

using testing_util::MakeSample;
using testing_util::MakeTempDir;
using testing_util::SameMat;

std::string WriteDataset(int rows, bool with_actions) {
  std::string dir = MakeTempDir();
  auto writer = DatasetWriter::Create(dir);
  EXPECT_TRUE(writer.ok()) << writer.status();
  for (int i = 0; i < rows; ++i) EXPECT_TRUE((*writer)->Append(MakeSample(i, with_actions)).ok());
  EXPECT_TRUE((*writer)->Finish().ok());
  return dir;
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadText(const std::string& path) { return base::ReadFile(path).value(); }

TEST(Dataset, RoundTripsWayfastSamplesBitExactly) {
  std::string dir = WriteDataset(3, /*with_actions=*/false);
  auto dataset = Dataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  ASSERT_EQ((*dataset)->size(), 3u);
  EXPECT_FALSE((*dataset)->has_actions());
  EXPECT_EQ((*dataset)->height(), 12);
  EXPECT_EQ((*dataset)->width(), 16);
  for (int i = 0; i < 3; ++i) {
    Sample want = MakeSample(i, false);
    auto got = (*dataset)->Get(i);
    ASSERT_TRUE(got.ok()) << got.status();
    EXPECT_TRUE(SameMat(got->color, want.color));
    EXPECT_TRUE(SameMat(got->depth, want.depth));
    EXPECT_TRUE(SameMat(got->path, want.path));
    EXPECT_TRUE(SameMat(got->mu, want.mu));
    EXPECT_TRUE(SameMat(got->nu, want.nu));
    EXPECT_FALSE(got->has_actions());
  }
}

TEST(Dataset, RoundTripsBadgrFields) {
  std::string dir = WriteDataset(4, /*with_actions=*/true);
  auto dataset = Dataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  EXPECT_TRUE((*dataset)->has_actions());
  for (int i = 0; i < 4; ++i) {
    Sample want = MakeSample(i, true);
    auto got = (*dataset)->Get(i);
    ASSERT_TRUE(got.ok());
    EXPECT_EQ(got->actions, want.actions);
    EXPECT_EQ(got->collision, want.collision);
    EXPECT_EQ(got->done, want.done);
  }
}

TEST(Dataset, WritesTheGoldenCsvOfFormatMd) {
  std::string dir = WriteDataset(1, /*with_actions=*/true);
  EXPECT_EQ(ReadText(dir + "/data.csv"),
            "color,depth,path,mu,nu,actions,collision,done\n"
            "color/000000.png,depth/000000.png,path/000000.png,mu/000000.png,nu/000000.png,"
            "1:0;1.25:-0.5;0.75:1;1:0;1:0;1:0;1:0;1:0,00011111,00000000\n");
}

TEST(Dataset, ReadsImageColumnsByPositionWhateverTheirNames) {
  std::string dir = WriteDataset(2, false);
  std::string csv = ReadText(dir + "/data.csv");
  csv.replace(0, csv.find('\n'), "image,depth_img,path_img,mu_img,nu_img,extra");
  std::string rows = csv.substr(csv.find('\n') + 1);
  std::string out = csv.substr(0, csv.find('\n') + 1);
  for (size_t start = 0; start < rows.size();) {
    size_t end = rows.find('\n', start);
    out += rows.substr(start, end - start) + ",ignored\r\n";
    start = end + 1;
  }
  WriteText(dir + "/data.csv", out);
  auto dataset = Dataset::Open(dir);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  EXPECT_EQ((*dataset)->size(), 2u);
  EXPECT_TRUE((*dataset)->Get(1).ok());
}

TEST(Dataset, CacheStaysWithinItsBudget) {
  std::string dir = WriteDataset(6, true);
  DatasetOptions options;
  options.cache_bytes = 2 * SampleCache::CostBytes(MakeSample(0, true));
  auto dataset = Dataset::Open(dir, options);
  ASSERT_TRUE(dataset.ok());
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < (*dataset)->size(); ++i) ASSERT_TRUE((*dataset)->Get(i).ok());
  }
  EXPECT_LE((*dataset)->cache_used_bytes(), options.cache_bytes);
  EXPECT_GT((*dataset)->cache_used_bytes(), 0u);
}

TEST(Dataset, GetCatchesAFileBrokenAfterOpen) {
  std::string dir = WriteDataset(2, false);
  DatasetOptions options;
  options.cache_bytes = 0;
  auto dataset = Dataset::Open(dir, options);
  ASSERT_TRUE(dataset.ok());
  cv::imwrite(dir + "/depth/000001.png", cv::Mat(12, 16, CV_8UC1, cv::Scalar(3)));
  auto got = (*dataset)->Get(1);
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.status().message().find("depth/000001.png"), std::string::npos);
  EXPECT_NE(got.status().message().find("row 1"), std::string::npos);
  EXPECT_NE(got.status().message().find("8-bit"), std::string::npos) << got.status();
}

TEST(DatasetWriter, RejectsSamplesOfTheWrongType) {
  auto writer = DatasetWriter::Create(MakeTempDir());
  ASSERT_TRUE(writer.ok());
  Sample s = MakeSample(0, false);
  s.depth.convertTo(s.depth, CV_8UC1);
  Status status = (*writer)->Append(s);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("depth"), std::string::npos);
}

TEST(DatasetWriter, RejectsMixingBadgrAndPlainSamples) {
  auto writer = DatasetWriter::Create(MakeTempDir());
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Append(MakeSample(0, true)).ok());
  EXPECT_FALSE((*writer)->Append(MakeSample(1, false)).ok());
}

// Malformed datasets: each case breaks a freshly written 3-row BADGR dataset; Open must
// fail with a message containing `expect` (the file and/or the row).
struct Malformed {
  const char* name;
  std::function<void(const std::string& dir)> corrupt;
  const char* expect;
};

void ReplaceInCsv(const std::string& dir, const std::string& from, const std::string& to) {
  std::string csv = ReadText(dir + "/data.csv");
  size_t at = csv.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  csv.replace(at, from.size(), to);
  WriteText(dir + "/data.csv", csv);
}

const Malformed kMalformed[] = {
    {"MissingCsv", [](const std::string& d) { std::filesystem::remove(d + "/data.csv"); },
     "data.csv"},
    {"EmptyCsv", [](const std::string& d) { WriteText(d + "/data.csv", ""); }, "empty"},
    {"ShortHeader", [](const std::string& d) { WriteText(d + "/data.csv", "color,depth\n"); },
     "at least 5"},
    {"MissingColorFile",
     [](const std::string& d) { std::filesystem::remove(d + "/color/000001.png"); },
     "color/000001.png"},
    {"EightBitDepth",
     [](const std::string& d) {
       cv::imwrite(d + "/depth/000001.png", cv::Mat(12, 16, CV_8UC1, cv::Scalar(9)));
     },
     "depth/000001.png"},
    {"GreyColour",
     [](const std::string& d) {
       cv::imwrite(d + "/color/000002.png", cv::Mat(12, 16, CV_8UC1, cv::Scalar(9)));
     },
     "row 2"},
    {"MaskWrongSize",
     [](const std::string& d) {
       cv::imwrite(d + "/mu/000001.png", cv::Mat(10, 16, CV_8UC1, cv::Scalar(9)));
     },
     "mu/000001.png"},
    {"SixteenBitMask",
     [](const std::string& d) {
       cv::imwrite(d + "/path/000001.png", cv::Mat(12, 16, CV_16UC1, cv::Scalar(9)));
     },
     "16-bit"},
    {"NotAPng", [](const std::string& d) { WriteText(d + "/nu/000001.png", "GIF89a...."); },
     "not a PNG"},
    {"TruncatedPng",
     [](const std::string& d) {
       std::string png = ReadText(d + "/nu/000001.png");
       WriteText(d + "/nu/000001.png", png.substr(0, 12));
     },
     "truncated"},
    {"WrongFieldCount", [](const std::string& d) { ReplaceInCsv(d, ",00000000\n", "\n"); },
     "row 0 (line 2)"},
    {"BadAction", [](const std::string& d) { ReplaceInCsv(d, "1.25:-0.5", "1.25:x"); }, "row 0"},
    {"CollisionGoesBack", [](const std::string& d) { ReplaceInCsv(d, "00011111", "00011101"); },
     "collision"},
    {"DoneTooShort", [](const std::string& d) { ReplaceInCsv(d, ",00000000\n", ",0000000\n"); },
     "done"},
    {"OnlyOneBadgrColumn", [](const std::string& d) { ReplaceInCsv(d, "collision,done", "c2,d2"); },
     "BADGR"},
    {"UnterminatedQuote", [](const std::string& d) { ReplaceInCsv(d, "color/000002", "\"c"); },
     "row 2"},
};

class DatasetRejects : public ::testing::TestWithParam<Malformed> {};

TEST_P(DatasetRejects, WithAnErrorNamingTheProblem) {
  std::string dir = WriteDataset(3, /*with_actions=*/true);
  GetParam().corrupt(dir);
  auto dataset = Dataset::Open(dir);
  ASSERT_FALSE(dataset.ok());
  EXPECT_NE(dataset.status().message().find(GetParam().expect), std::string::npos)
      << dataset.status();
}

INSTANTIATE_TEST_SUITE_P(Table, DatasetRejects, ::testing::ValuesIn(kMalformed),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace fedec::data
