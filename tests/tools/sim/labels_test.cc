#include "tools/sim/labels.h"

#include <vector>

#include "tools/sim/robot_data.h"
#include "tools/sim/terrain.h"
#include "gtest/gtest.h"

namespace fedec::sim {
namespace {

struct LabelTally {
  int samples = 0;
  int with_path = 0;
  int with_collision = 0;
  int path_pixels = 0;
  int zero_pixels = 0;
};

// Re-casts every path pixel's ray through the whole world (no culling) and checks its
// label against the world: a nonzero mu is the mu of the terrain the pixel shows; a zero
// is on an obstacle or on the ground where the robot's future ends in a collision.
void CheckLabelsAgreeWithWorld(Environment env, uint64_t seed, int samples, LabelTally* tally) {
  RobotDataOptions options;
  options.environment = env;
  options.seed = seed;
  RobotDataGenerator generator(options);
  const World& world = generator.world();
  const Camera& camera = generator.camera();
  for (int i = 0; i < samples; ++i) {
    SynthSample s = generator.Next();
    const data::Sample& d = s.sample;
    bool future_collides = false;
    for (const RobotState& st : s.future) future_collides |= st.collided;
    ++tally->samples;
    tally->with_collision += future_collides;
    tally->with_path += cv::countNonZero(d.path) > 0;
    const cv::Vec3f origin = camera.Origin(s.pose);
    for (int r = 0; r < d.path.rows; ++r) {
      for (int c = 0; c < d.path.cols; ++c) {
        const uint8_t path = d.path.at<uint8_t>(r, c), mu = d.mu.at<uint8_t>(r, c);
        const uint8_t nu = d.nu.at<uint8_t>(r, c);
        if (path == 0) {
          ASSERT_EQ(mu, 0);
          ASSERT_EQ(nu, 0);
          continue;
        }
        ASSERT_EQ(path, 255);
        ++tally->path_pixels;
        const Hit hit = world.CastRay(origin, camera.Ray(s.pose, r, c), kRenderRangeM);
        ASSERT_NE(hit.kind, Hit::Kind::kSky) << "path pixel on the sky at " << r << "," << c;
        if (mu != 0) {
          ASSERT_EQ(hit.kind, Hit::Kind::kGround)
              << EnvironmentName(env) << " sample " << i << " pixel " << r << "," << c;
          const TerrainSpec& t = Terrain(world.TerrainAt(hit.point[0], hit.point[1]));
          ASSERT_EQ(mu, TractionByte(t.mu)) << t.name << " at " << r << "," << c;
          ASSERT_EQ(nu, TractionByte(t.nu)) << t.name;
        } else {
          ++tally->zero_pixels;
          ASSERT_EQ(nu, 0);
          ASSERT_TRUE(hit.kind == Hit::Kind::kObstacle || future_collides)
              << "zero label on free ground at " << r << "," << c;
        }
      }
    }
    // BADGR labels agree with the same future: a collision within the action horizon
    // shows in the flags.
    ASSERT_EQ(d.actions.size(), 8u);
    bool collides_within_horizon = false;
    const size_t horizon_states = 8 * static_cast<size_t>(generator.robot().substeps());
    for (size_t k = 0; k < s.future.size() && k <= horizon_states; ++k) {
      collides_within_horizon |= s.future[k].collided;
    }
    ASSERT_EQ(d.collision.back() == 1, collides_within_horizon) << "sample " << i;
  }
}

TEST(Labels, PathPixelsAgreeWithTheWorldInEveryEnvironment) {
  LabelTally tally;
  for (Environment env : AllEnvironments()) {
    CheckLabelsAgreeWithWorld(env, 11 + static_cast<uint64_t>(env), 60, &tally);
    if (HasFatalFailure()) return;
  }
  std::printf(
      "labels: %d samples, %d with a path, %d with a collision ahead, %d path pixels, "
      "%d of them zero\n",
      tally.samples, tally.with_path, tally.with_collision, tally.path_pixels, tally.zero_pixels);
  // The checks above must have had something to check.
  EXPECT_GT(tally.with_path, tally.samples * 3 / 4);
  EXPECT_GT(tally.with_collision, tally.samples / 20);
  EXPECT_GT(tally.zero_pixels, 0);
}

// A scene for the obstacle labels: grass, the robot at the origin facing +x, its future a
// straight 3 m drive along y = 0, and two tree trunks (radius 0.2 m, 2 m tall) 2.5 m
// ahead: `near` 0.8 m to the side of the path (0.6 m from it to the bark), `far` 2.5 m.
struct ObstacleScene {
  World world{"test", 10, 0.5f, 1};
  RobotSpec robot;
  Camera camera{CameraSpec{}};
  Frame frame;
  std::vector<RobotState> future;

  ObstacleScene() {
    for (float y : {0.8f, 2.5f}) {
      Obstacle trunk;
      trunk.x = 2.5f;
      trunk.y = y;
      trunk.z_max = 2.0f;
      trunk.radius = 0.2f;
      world.obstacles().push_back(trunk);
    }
    Rng rng(3);
    frame = Render(world, camera, Pose2D{}, rng);
    for (int i = 0; i <= 60; ++i) future.push_back({Pose2D{0.05f * i, 0, 0}, false, -1});
  }

  // Pixels of obstacle `index` no higher than the body + 0.1 m, and how many of them are
  // labelled path = 255, mu = nu = 0.
  std::pair<int, int> LowPixelsAndZeroLabels(const WayfastLabels& labels, int index) const {
    int low = 0, zero = 0;
    for (int r = 0; r < frame.obstacle.rows; ++r) {
      for (int c = 0; c < frame.obstacle.cols; ++c) {
        if (frame.obstacle.at<int32_t>(r, c) != index) continue;
        const bool is_low = frame.point.at<cv::Vec3f>(r, c)[2] <= robot.height_m + 0.1f;
        const bool is_zero = labels.path.at<uint8_t>(r, c) == 255 &&
                             labels.mu.at<uint8_t>(r, c) == 0 && labels.nu.at<uint8_t>(r, c) == 0;
        EXPECT_TRUE(is_low || labels.path.at<uint8_t>(r, c) == 0)
            << "label above the body's height at " << r << "," << c;
        low += is_low;
        zero += is_zero;
      }
    }
    return {low, zero};
  }
};

TEST(Labels, ObstacleWithinReachOfTheFuturePathIsLabelledUntraversableUpToBodyHeight) {
  ObstacleScene scene;
  const WayfastLabels labels =
      PaintWayfastLabels(scene.world, scene.robot, scene.frame, scene.future);
  const auto [near_low, near_zero] = scene.LowPixelsAndZeroLabels(labels, 0);
  const auto [far_low, far_zero] = scene.LowPixelsAndZeroLabels(labels, 1);
  // Golden counts of this scene (96 x 128, default camera).
  EXPECT_EQ(near_low, 70);
  EXPECT_EQ(near_zero, 70);
  EXPECT_EQ(far_low, 97);
  EXPECT_EQ(far_zero, 0);
}

TEST(Labels, ObstacleBeyondTheReachIsLeftUnlabelled) {
  ObstacleScene scene;
  const WayfastLabels labels = PaintWayfastLabels(scene.world, scene.robot, scene.frame,
                                                  scene.future, {.obstacle_reach_m = 0.5f});
  EXPECT_EQ(scene.LowPixelsAndZeroLabels(labels, 0).second, 0);
  EXPECT_EQ(scene.LowPixelsAndZeroLabels(labels, 1).second, 0);
}

TEST(Labels, GroundBesideTheObstaclesKeepsItsTerrainTraction) {
  ObstacleScene scene;
  const WayfastLabels labels =
      PaintWayfastLabels(scene.world, scene.robot, scene.frame, scene.future);
  int ground_on_path = 0;
  for (int r = 0; r < labels.path.rows; ++r) {
    for (int c = 0; c < labels.path.cols; ++c) {
      if (labels.path.at<uint8_t>(r, c) == 0 ||
          static_cast<Hit::Kind>(scene.frame.hit_kind.at<uint8_t>(r, c)) != Hit::Kind::kGround) {
        continue;
      }
      ++ground_on_path;
      ASSERT_EQ(labels.mu.at<uint8_t>(r, c), TractionByte(Terrain(TerrainId::kGrass).mu));
      ASSERT_EQ(labels.nu.at<uint8_t>(r, c), TractionByte(Terrain(TerrainId::kGrass).nu));
    }
  }
  EXPECT_GT(ground_on_path, 100);
}

TEST(RobotData, IsDeterministicForASeed) {
  RobotDataOptions options;
  options.environment = Environment::kPark;
  options.seed = 5;
  RobotDataGenerator a(options), b(options);
  options.seed = 6;
  RobotDataGenerator c(options);
  for (int i = 0; i < 5; ++i) {
    data::Sample sa = a.Next().sample, sb = b.Next().sample, sc = c.Next().sample;
    EXPECT_EQ(cv::norm(sa.color, sb.color, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(sa.depth, sb.depth, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(sa.mu, sb.mu, cv::NORM_INF), 0);
    EXPECT_EQ(sa.actions, sb.actions);
    EXPECT_GT(cv::norm(sa.color, sc.color, cv::NORM_L1), 0);
  }
}

TEST(RobotData, SamplesHaveTheWayfastTypesAndSize) {
  RobotDataOptions options;
  options.camera.height = 48;
  options.camera.width = 64;
  RobotDataGenerator generator(options);
  data::Sample s = generator.Next().sample;
  EXPECT_EQ(s.color.type(), CV_8UC3);
  EXPECT_EQ(s.depth.type(), CV_16UC1);
  EXPECT_EQ(s.path.type(), CV_8UC1);
  EXPECT_EQ(s.color.rows, 48);
  EXPECT_EQ(s.color.cols, 64);
  EXPECT_EQ(s.depth.size(), s.color.size());
}

}  // namespace
}  // namespace fedec::sim

namespace fedec::sim {
namespace {

struct GreenPathStats {
  cv::Vec3d mean_bgr;
  double mean_mu;
  int pixels;
};

// Path pixels on green vegetation terrain (`green`) in `env`: their mean colour and label.
GreenPathStats GreenPath(Environment env, TerrainId green) {
  RobotDataOptions options;
  options.environment = env;
  options.seed = 21;
  RobotDataGenerator generator(options);
  GreenPathStats out{{0, 0, 0}, 0, 0};
  for (int i = 0; i < 60; ++i) {
    SynthSample s = generator.Next();
    for (int r = 0; r < s.sample.path.rows; ++r) {
      for (int c = 0; c < s.sample.path.cols; ++c) {
        const uint8_t mu = s.sample.mu.at<uint8_t>(r, c);
        if (mu == 0) continue;  // Off the path, or a collision.
        const cv::Vec3f& p = s.frame.point.at<cv::Vec3f>(r, c);
        if (generator.world().TerrainAt(p[0], p[1]) != green) continue;
        out.mean_bgr += cv::Vec3d(s.sample.color.at<cv::Vec3b>(r, c));
        out.mean_mu += mu;
        ++out.pixels;
      }
    }
  }
  if (out.pixels > 0) {
    out.mean_bgr /= out.pixels;
    out.mean_mu /= out.pixels;
  }
  return out;
}

// The concept shift that pulls a single model apart: on the driven path, the forest's
// undergrowth and the park's lawn look alike in the camera but carry opposite labels.
TEST(Labels, GreenVegetationLooksAlikeButMeansOppositeThingsInForestAndPark) {
  const GreenPathStats forest = GreenPath(Environment::kForest, TerrainId::kUndergrowth);
  const GreenPathStats park = GreenPath(Environment::kPark, TerrainId::kGrass);
  ASSERT_GT(forest.pixels, 1000);
  ASSERT_GT(park.pixels, 1000);
  std::printf(
      "green path pixels: forest undergrowth BGR (%.0f %.0f %.0f) mu %.0f/255, park "
      "grass BGR (%.0f %.0f %.0f) mu %.0f/255\n",
      forest.mean_bgr[0], forest.mean_bgr[1], forest.mean_bgr[2], forest.mean_mu, park.mean_bgr[0],
      park.mean_bgr[1], park.mean_bgr[2], park.mean_mu);
  // Both green (G the largest channel) ...
  EXPECT_GT(forest.mean_bgr[1], forest.mean_bgr[2]);
  EXPECT_GT(park.mean_bgr[1], park.mean_bgr[2]);
  // ... but one carries the robot and the other does not.
  EXPECT_GT(park.mean_mu - forest.mean_mu, 120.0);
}

}  // namespace
}  // namespace fedec::sim
