// Environments of the synthetic fleet, after the paper's three: a forest, a park (semi-
// urban) and a parking lot (urban). BuildWorld draws one robot's world: its own layout of
// terrain and obstacles, and its own lighting within the environment's ranges, so that
// robots of one environment look alike but are not copies.
//
// The environments differ in look (terrain mix, obstacles, sky or canopy, light) and in
// meaning: the forest floor's green undergrowth looks like the park's lawn but bogs the
// robot down (mu 0.22 against 0.88), forest bushes are the same green and stop it, and
// the park's sand looks like the forest's firm dirt trail. A model fitted to one
// environment therefore mispredicts another, which is the non-IID setting of the paper.
//
// Thread-safety: pure functions of their arguments and the Rng they advance.
#ifndef FEDEC_TOOLS_SIM_ENVIRONMENT_H_
#define FEDEC_TOOLS_SIM_ENVIRONMENT_H_

#include <memory>
#include <span>
#include <string_view>

#include "common/base/statusor.h"
#include "tools/sim/camera.h"
#include "tools/sim/rng.h"
#include "tools/sim/world.h"

namespace fedec::sim {

enum class Environment { kForest, kPark, kParking };

const char* EnvironmentName(Environment environment);
// "forest", "park", "parking"; errors list the known names.
StatusOr<Environment> ParseEnvironment(std::string_view name);
std::span<const Environment> AllEnvironments();

std::unique_ptr<World> BuildWorld(Environment environment, Rng& rng);

// The robot's camera mounting varies a little from robot to robot (pitch +-2 degrees).
CameraSpec VaryCamera(const CameraSpec& base, Rng& rng);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_ENVIRONMENT_H_
