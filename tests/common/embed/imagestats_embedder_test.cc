#include "common/embed/imagestats_embedder.h"

#include <cmath>

#include "tools/sim/robot_data.h"
#include "gtest/gtest.h"

namespace fedec::embed {
namespace {

data::Sample SynthSample(sim::Environment env, int h = 96, int w = 128) {
  sim::RobotDataOptions options;
  options.environment = env;
  options.camera.height = h;
  options.camera.width = w;
  sim::RobotDataGenerator generator(options);
  return generator.Next().sample;
}

TEST(ImageStats, IsUnitLengthAndDeterministic) {
  ImageStatsEmbedder e;
  data::Sample s = SynthSample(sim::Environment::kForest);
  auto a = e.Embed(s), b = e.Embed(s);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(a->size(), static_cast<size_t>(ImageStatsEmbedder::kDim));
  // Exact on every CPU: the same binary embeds the same sample twice.
  EXPECT_EQ(*a, *b);
  double n = 0;
  for (float x : *a) {
    EXPECT_TRUE(std::isfinite(x));
    n += double{x} * x;
  }
  EXPECT_NEAR(n, 1.0, 1e-5);
}

TEST(ImageStats, AcceptsAnyImageSize) {
  ImageStatsEmbedder e;
  EXPECT_TRUE(e.Embed(SynthSample(sim::Environment::kPark, 48, 64)).ok());
}

TEST(ImageStats, HandlesBlankImages) {
  ImageStatsEmbedder e;
  data::Sample s;
  s.color = cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(0));
  s.depth = cv::Mat(8, 8, CV_16UC1, cv::Scalar::all(0));
  auto v = e.Embed(s);
  ASSERT_TRUE(v.ok());
  for (float x : *v) EXPECT_TRUE(std::isfinite(x));
}

TEST(ImageStats, RejectsWrongImageTypes) {
  ImageStatsEmbedder e;
  data::Sample s = SynthSample(sim::Environment::kParking, 48, 64);
  data::Sample grey = s;
  grey.color = cv::Mat(48, 64, CV_8UC1, cv::Scalar(1));
  EXPECT_FALSE(e.Embed(grey).ok());
  data::Sample shallow = s;
  s.depth.convertTo(shallow.depth, CV_8UC1);
  auto bad = e.Embed(shallow);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("depth"), std::string::npos);
}

}  // namespace
}  // namespace fedec::embed
