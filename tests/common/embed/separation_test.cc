// The property Fed-EC's clustering rests on: for the default fleet (nine robots, three
// per environment, each robot with its own world), the mean embeddings of robots in the
// same environment are much closer than those of robots in different environments. The
// fleet here has the default's shape and seeds, with fewer samples per robot to keep the
// test fast.
#include <cstdio>
#include <vector>

#include "common/data/split.h"
#include "common/embed/embedder.h"
#include "common/embed/imagestats_embedder.h"
#include "common/embed/onnx_embedder.h"
#include "tools/sim/fleet.h"
#include "tools/sim/robot_data.h"
#include "gtest/gtest.h"

namespace fedec::embed {
namespace {

class VectorSource final : public data::SampleSource {
 public:
  size_t size() const override { return samples.size(); }
  StatusOr<data::Sample> Get(size_t i) const override { return samples[i]; }
  std::vector<data::Sample> samples;
};

constexpr int kSamplesPerRobot = 150;

struct Robot {
  sim::Environment environment;
  VectorSource data;
};

const std::vector<Robot>& DefaultFleetSamples() {
  static const std::vector<Robot>* fleet = [] {
    auto* robots = new std::vector<Robot>;
    sim::FleetSpec spec;  // The default: 9 + 2 robots, 96 x 128, seed 1.
    for (const sim::FleetRobot& r : sim::PlanFleet(spec)) {
      if (r.joins_later) continue;
      sim::RobotDataOptions options;
      options.environment = r.environment;
      options.seed = r.seed;  // The same robots `fedec synth` writes.
      sim::RobotDataGenerator generator(options);
      Robot robot{r.environment, {}};
      for (int i = 0; i < kSamplesPerRobot; ++i)
        robot.data.samples.push_back(generator.Next().sample);
      robots->push_back(std::move(robot));
    }
    return robots;
  }();
  return *fleet;
}

struct Separation {
  double ratio;  // min(distance between environments) / max(distance within one).
  int nn_agree;  // Robots whose nearest other robot is in the same environment.
  int robots;
};

// Embeds `samples_per_robot` samples of each robot, spread evenly over its 150 (frames
// of one episode are alike; spreading them averages over more episodes).
Separation Measure(Embedder& embedder, size_t samples_per_robot) {
  const auto& fleet = DefaultFleetSamples();
  std::vector<size_t> spread;
  for (size_t i = 0; i < samples_per_robot; ++i) {
    spread.push_back(i * kSamplesPerRobot / samples_per_robot);
  }
  std::vector<std::vector<float>> means;
  for (const Robot& r : fleet) {
    data::SubsetSource subset(&r.data, spread);
    auto mean = MeanEmbedding(subset, embedder);
    EXPECT_TRUE(mean.ok()) << mean.status();
    means.push_back(*mean);
  }
  double within = 0, between = 1e30;
  Separation out{0, 0, static_cast<int>(fleet.size())};
  for (size_t a = 0; a < fleet.size(); ++a) {
    double nearest = 1e30;
    bool nearest_same = false;
    for (size_t b = 0; b < fleet.size(); ++b) {
      if (a == b) continue;
      const double d = EmbeddingDistance(means[a], means[b]);
      const bool same = fleet[a].environment == fleet[b].environment;
      if (same) within = std::max(within, d);
      if (!same) between = std::min(between, d);
      if (d < nearest) {
        nearest = d;
        nearest_same = same;
      }
    }
    out.nn_agree += nearest_same;
  }
  out.ratio = between / within;
  std::printf(
      "%s, %zu samples a robot: largest within-environment distance %.4g, smallest "
      "between-environment distance %.4g, ratio %.2f; nearest neighbour in the same "
      "environment for %d of %d robots\n",
      embedder.name().c_str(), samples_per_robot, within, between, out.ratio, out.nn_agree,
      out.robots);
  return out;
}

TEST(Separation, ImageStatsSeparatesTheEnvironmentsOfTheDefaultFleet) {
  ImageStatsEmbedder embedder;
  const Separation s = Measure(embedder, kSamplesPerRobot);
  EXPECT_GT(s.ratio, 2.0);
  EXPECT_EQ(s.nn_agree, s.robots);
}

TEST(Separation, RandomWeightOnnxResNetFindsEachRobotsEnvironmentAsNearestNeighbour) {
  auto embedder =
      OnnxEmbedder::Load(std::string(FEDEC_SOURCE_DIR) + "/tests/data/embed/resnet18_grid.onnx");
  ASSERT_TRUE(embedder.ok()) << embedder.status();
  // The committed network has random weights (no ImageNet weights can be downloaded
  // here), and OpenCV needs ~0.1 s an image, so this is the weaker check: the environments
  // still separate, by a smaller margin than imagestats'. See docs/data-and-embeddings.md for the ratios.
  const Separation s = Measure(**embedder, 10);
  EXPECT_GT(s.ratio, 1.0);
  EXPECT_EQ(s.nn_agree, s.robots);
}

}  // namespace
}  // namespace fedec::embed
