// The contact sheet of `fedec synth --preview PNG`: for each environment one row of
// frames, each shown as three tiles (colour | depth, near = warm, no return = black |
// labels: the path over a dimmed image, red = mu 0 through green = mu 1), so that a
// person can check at a glance what the fleet's robots see and how it is labelled.
//
// Thread-safety: pure function.
#ifndef FEDEC_TOOLS_SIM_PREVIEW_H_
#define FEDEC_TOOLS_SIM_PREVIEW_H_

#include <string>

#include "common/base/status.h"
#include "tools/sim/fleet.h"

namespace fedec::sim {

// The sheet for robots made like `spec`'s (its image size and seed), `frames` a row.
cv::Mat MakeContactSheet(const FleetSpec& spec, int frames);
Status WriteContactSheet(const std::string& png_path, const FleetSpec& spec, int frames);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_PREVIEW_H_
