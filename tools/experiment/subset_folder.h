// WriteLeadingRowsFolder: a dataset folder that holds only the rows a robot keeps under
// --data-fraction (its leading rows, robot_data.h), so that a fedec-robot daemon, which
// trains and embeds over a whole folder, sees exactly the rows the experiment's other
// modes see. The folder has a data.csv of the header and the kept rows, and symlinks to
// every other entry of the robot's folder (the image folders); no image is copied.
//
// The result is checked, not assumed: the new folder is opened and its rows, and the
// train/validation split fedec-robot makes of it, must equal the robot's kept rows and
// split (FAILED_PRECONDITION otherwise, e.g. a tiny dataset whose split had to move a
// row to keep both sides non-empty).
//
// Thread-safety: a function of its inputs and the file system.
#ifndef FEDEC_TOOLS_EXPERIMENT_SUBSET_FOLDER_H_
#define FEDEC_TOOLS_EXPERIMENT_SUBSET_FOLDER_H_

#include <string>

#include "common/base/status.h"
#include "tools/experiment/robot_data.h"

namespace fedec::experiment {

// Writes `dir` (created; must not exist or be empty) for `robot`.
Status WriteLeadingRowsFolder(const RobotData& robot, const std::string& dir);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_SUBSET_FOLDER_H_
