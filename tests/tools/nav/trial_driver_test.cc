#include "tools/nav/trial_driver.h"

#include <filesystem>
#include <fstream>

#include "gtest/gtest.h"
#include "tests/tools/nav/test_worlds.h"

namespace fedec::nav {
namespace {

using testing::AcrossTheLawn;
using testing::LawnWithATree;

TEST(TrialDriver, TheMpcOracleDrivesRoundTheTreeAndHasNoModelFigures) {
  const auto world = LawnWithATree();
  const NavTrialOptions trial;
  TrialDriverOptions o;
  o.oracle = true;
  StatusOr<std::unique_ptr<TrialDriver>> driver = TrialDriver::Create(o, trial);
  ASSERT_TRUE(driver.ok()) << driver.status();
  EXPECT_EQ((*driver)->preset(), "oracle");
  StatusOr<TrialResult> r = (*driver)->Run(*world, AcrossTheLawn(40), trial, 3);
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
  StatusOr<TrialResult> r = (*driver)->Run(*world, AcrossTheLawn(40), trial, 3);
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
}  // namespace fedec::nav
