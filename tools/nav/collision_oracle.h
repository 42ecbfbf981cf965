// The collision oracle: what a perfect BADGR would predict for an action sequence, found
// by driving the sim robot (tools/sim/robot.h: its own traction, its collisions) along
// it. Used to drive the sampling planner without a model (`fedec nav --oracle
// --oracle-sampling`) and to judge a model's predictions in the loop.
//
// Thread-safety: a pure function of its arguments (the world is read-only).
#ifndef FEDEC_TOOLS_NAV_COLLISION_ORACLE_H_
#define FEDEC_TOOLS_NAV_COLLISION_ORACLE_H_

#include <span>

#include "tools/sim/robot.h"
#include "tools/sim/world.h"
#include "robot/nav/control_sequence.h"

namespace fedec::nav {

// collided[t] = 1 from the action step of `controls` (each held for action_dt_s, the last
// held beyond its end) in which the sim robot driving them from `start` hits an obstacle,
// else 0. REQUIRES: !controls.empty(), action_dt_s a whole multiple of robot.dt_s.
void CollisionSteps(const sim::World& world, const sim::RobotSpec& robot, double action_dt_s,
                    const robot::nav::State& start, const robot::nav::ControlSequence& controls,
                    std::span<double> collided);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_COLLISION_ORACLE_H_
