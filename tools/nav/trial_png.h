// Trial picture: a top-down view of the synthetic world with one trial's path drawn over
// it, as the paper's Fig. 4. Terrain cells in their albedo colour, obstacle footprints in
// theirs (darkened), the path in red, the start as a white dot, the goal's 1.5 m circle in
// blue and a collision as a black cross. One pixel per world cell (0.1 m), north up.
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_NAV_TRIAL_PNG_H_
#define FEDEC_TOOLS_NAV_TRIAL_PNG_H_

#include <string>

#include "common/base/status.h"
#include "tools/sim/world.h"
#include "opencv2/core.hpp"
#include "tools/nav/nav_trial.h"

namespace fedec::nav {

// CV_8UC3 BGR, world.cells() square.
cv::Mat DrawTrial(const sim::World& world, const sim::Pose2D& start, const TrialResult& trial,
                  double reached_m);

// Writes a PNG; kInternal naming the path if OpenCV cannot.
[[nodiscard]] Status WritePng(const std::string& path, const cv::Mat& image);

}  // namespace fedec::nav

#endif  // FEDEC_TOOLS_NAV_TRIAL_PNG_H_
