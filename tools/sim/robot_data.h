// RobotDataGenerator: the data one robot of the synthetic fleet records. It builds the
// robot's own world of its environment, drives episodes through it and takes a frame
// every `frame_every_steps` planning steps, each carrying both WayFAST labels (the future
// footprint over `path_steps` steps) and BADGR labels (the next `action_steps` commands
// and collisions), so that either model trains on the same folder.
//
// Deterministic: the same options give the same samples, bit for bit.
// Thread-safety: not thread-safe; one generator per thread.
#ifndef FEDEC_TOOLS_SIM_ROBOT_DATA_H_
#define FEDEC_TOOLS_SIM_ROBOT_DATA_H_

#include <memory>
#include <vector>

#include "common/data/sample.h"
#include "tools/sim/environment.h"
#include "tools/sim/episode.h"
#include "tools/sim/renderer.h"

namespace fedec::sim {

struct RobotDataOptions {
  Environment environment = Environment::kForest;
  uint64_t seed = 1;
  CameraSpec camera;
  RobotSpec robot;
  DriveOptions drive;
  int path_steps = 12;   // WayFAST footprint horizon: 12 x 0.25 s = 3 s.
  int action_steps = 8;  // BADGR horizon H.
  int frame_every_steps = 2;
};

// A sample with the ground truth it was made from (for tests and previews).
struct SynthSample {
  data::Sample sample;
  Frame frame;
  Pose2D pose;
  std::vector<RobotState> future;
};

class RobotDataGenerator {
 public:
  explicit RobotDataGenerator(const RobotDataOptions& options);

  SynthSample Next();

  const World& world() const { return *world_; }
  const Camera& camera() const { return camera_; }
  const RobotSpec& robot() const { return options_.robot; }

 private:
  RobotDataOptions options_;
  Rng rng_;
  std::unique_ptr<World> world_;
  Camera camera_;
  Episode episode_;
  int next_step_ = 0;
};

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_ROBOT_DATA_H_
