#include "robot/nav/trial_driver.h"

#include <filesystem>
#include <fstream>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

constexpr GeodeticPoint kDatum{40.1106, -88.2073, 220};

// A 24 x 24 m lawn with one tree trunk on the line from the start to the goal.
std::unique_ptr<sim::World> LawnWithATree() {
  auto world = std::make_unique<sim::World>("test", 12.0f, 0.1f, 7);
  sim::Obstacle tree;
  tree.kind = sim::ObstacleKind::kTreeTrunk;
  tree.shape = sim::Shape::kCylinder;
  tree.x = 0;
  tree.y = 0.2f;
  tree.radius = 0.4f;
  tree.z_min = 0;
  tree.z_max = 4;
  world->obstacles().push_back(tree);
  return world;
}

TrialSpec AcrossTheLawn() {
  StatusOr<LocalFrame> frame = LocalFrame::Create(kDatum);
  CHECK(frame.ok());
  TrialSpec spec;
  spec.start = {-6, 0, 0};
  spec.goal = frame->ToGeodetic({6, 0, 0});
  spec.datum = kDatum;
  spec.timeout_s = 40;
  return spec;
}

TEST(TrialDriver, TheMpcOracleDrivesRoundTheTreeAndHasNoModelFigures) {
  const auto world = LawnWithATree();
  const NavTrialOptions trial;
  TrialDriverOptions o;
  o.oracle = true;
  StatusOr<std::unique_ptr<TrialDriver>> driver = TrialDriver::Create(o, trial);
  ASSERT_TRUE(driver.ok()) << driver.status();
  EXPECT_EQ((*driver)->preset(), "oracle");
  StatusOr<TrialResult> r = (*driver)->Run(*world, AcrossTheLawn(), trial, 3);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome, TrialOutcome::kReached) << TrialOutcomeName(r->outcome);
  EXPECT_TRUE((*driver)->Audit().is_null());
  EXPECT_TRUE((*driver)->InLoopCollisionQuality().is_null());
  EXPECT_TRUE((*driver)->DrivenCollisionQuality().is_null());
}

TEST(TrialDriver, TheCollisionOracleDrivesTheSamplingPlannerWithoutColliding) {
  const auto world = LawnWithATree();
  const NavTrialOptions trial;
  TrialDriverOptions o;
  o.oracle = true;
  o.oracle_sampling = true;
  StatusOr<std::unique_ptr<TrialDriver>> driver = TrialDriver::Create(o, trial);
  ASSERT_TRUE(driver.ok()) << driver.status();
  EXPECT_EQ((*driver)->preset(), "collision-oracle");
  StatusOr<TrialResult> r = (*driver)->Run(*world, AcrossTheLawn(), trial, 3);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NE(r->outcome, TrialOutcome::kCollision) << TrialOutcomeName(r->outcome);
  EXPECT_FALSE(r->driven.empty());
  // The oracle's scores are the truth: nothing of the model's to judge.
  EXPECT_TRUE((*driver)->InLoopCollisionQuality().is_null());
}

TEST(TrialDriver, AModelFileThatIsMissingOrNotABlobIsNamed) {
  const NavTrialOptions trial;
  TrialDriverOptions o;
  o.model_path = (std::filesystem::path(::testing::TempDir()) / "no_such_model.blob").string();
  StatusOr<std::unique_ptr<TrialDriver>> missing = TrialDriver::Create(o, trial);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no_such_model.blob"), std::string::npos)
      << missing.status();

  o.model_path = (std::filesystem::path(::testing::TempDir()) / "driver_not_a_blob.blob").string();
  std::ofstream(o.model_path) << "not a weight blob";
  StatusOr<std::unique_ptr<TrialDriver>> garbage = TrialDriver::Create(o, trial);
  ASSERT_FALSE(garbage.ok());
  EXPECT_NE(garbage.status().message().find("driver_not_a_blob.blob"), std::string::npos)
      << garbage.status();
}

}  // namespace
}  // namespace fedec::robot::nav
