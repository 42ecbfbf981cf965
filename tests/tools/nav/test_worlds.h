// Small hand-made worlds and trials for the closed-loop nav tests: a 24 x 24 m lawn with
// one tree trunk on the line from the start to the goal, and the trial across it.
//
// Thread-safety: pure functions.
#ifndef FEDEC_TESTS_TOOLS_NAV_TEST_WORLDS_H_
#define FEDEC_TESTS_TOOLS_NAV_TEST_WORLDS_H_

#include <memory>

#include "common/base/check.h"
#include "tools/sim/world.h"
#include "robot/nav/geodesy.h"
#include "tools/nav/nav_trial.h"

namespace fedec::nav::testing {

// The datum of the synthetic worlds (`fedec nav`'s).
inline constexpr robot::nav::GeodeticPoint kTestDatum{40.1106, -88.2073, 220};

// A 24 x 24 m lawn with one tree trunk (radius 0.4 m) at (0, 0.2).
inline std::unique_ptr<sim::World> LawnWithATree() {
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

// From (-6, 0) facing east to a GPS goal at (6, 0), past the lawn's tree.
inline TrialSpec AcrossTheLawn(double timeout_s) {
  StatusOr<robot::nav::LocalFrame> frame = robot::nav::LocalFrame::Create(kTestDatum);
  CHECK(frame.ok());
  TrialSpec spec;
  spec.start = {-6, 0, 0};
  spec.goal = frame->ToGeodetic({6, 0, 0});
  spec.datum = kTestDatum;
  spec.timeout_s = timeout_s;
  return spec;
}

}  // namespace fedec::nav::testing

#endif  // FEDEC_TESTS_TOOLS_NAV_TEST_WORLDS_H_
