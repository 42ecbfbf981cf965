// Fleet: the synthetic fleet `fedec synth` writes. PlanFleet assigns every robot an
// environment (round robin forest, park, parking), a sample count (uniform in
// [samples_min, samples_max]) and a seed; the last `new_robots` robots are the ones that
// join later. WriteFleet renders each robot's data into OUT/<id>/ (a WayFAST-format
// dataset, common/data/FORMAT.md) and writes OUT/fleet.json:
//
//   {"seed": 1, "height": 96, "width": 128, "environments": ["forest", "park", "parking"],
//    "robots": [{"id": "robot-01", "environment": "forest", "joins_later": false,
//                "samples": 731, "dir": "robot-01", "seed": 123...}, ...]}
//
// fleet.json is ground truth for experiments and tests; the server never sees it.
// Deterministic for a FleetSpec whatever the thread count: each robot draws from its own
// seed.
//
// Thread-safety: WriteFleet runs `threads` workers internally; the progress callback is
// called from them under a lock.
#ifndef FEDEC_TOOLS_SIM_FLEET_H_
#define FEDEC_TOOLS_SIM_FLEET_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/base/status.h"
#include "tools/sim/environment.h"

namespace fedec::sim {

struct FleetSpec {
  int robots = 9;      // Robots that train from the start.
  int new_robots = 2;  // Robots that join later.
  int samples_min = 450;
  int samples_max = 1000;
  int height = 96;
  int width = 128;
  uint64_t seed = 1;
};

struct FleetRobot {
  std::string id;  // "robot-01", ...
  Environment environment;
  int samples;
  bool joins_later;
  uint64_t seed;
};

// REQUIRES: a valid spec (see ValidateFleetSpec).
std::vector<FleetRobot> PlanFleet(const FleetSpec& spec);
Status ValidateFleetSpec(const FleetSpec& spec);

struct FleetReport {
  int samples = 0;
  double seconds = 0;
  double frames_per_s = 0;
};

// progress(samples written so far, total).
using FleetProgress = std::function<void(int done, int total)>;

StatusOr<FleetReport> WriteFleet(const std::string& out_dir, const FleetSpec& spec, int threads,
                                 const FleetProgress& progress = nullptr);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_FLEET_H_
