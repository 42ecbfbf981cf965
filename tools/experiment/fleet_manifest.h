// FleetManifest: what an experiment knows about a fleet folder written by `fedec synth`,
// read from DIR/fleet.json (tools/sim/fleet.h): each robot's id, dataset folder,
// environment (the ground truth the clustering is scored against) and whether it is a
// robot that joins later (it trains nothing in the federation and is handed a model).
//
// Thread-safety: a value type; ReadFleetManifest is a pure function of the file.
#ifndef FEDEC_TOOLS_EXPERIMENT_FLEET_MANIFEST_H_
#define FEDEC_TOOLS_EXPERIMENT_FLEET_MANIFEST_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::experiment {

struct FleetMember {
  std::string id;           // "robot-01"; a valid robot id (proto::IsValidRobotId).
  std::string dir;          // Absolute dataset folder.
  std::string environment;  // "forest", "park", "parking", ...
  bool joins_later = false;
};

struct FleetManifest {
  std::string dir;
  std::vector<std::string> environments;  // In fleet.json order.
  std::vector<FleetMember> robots;        // In fleet.json order.
  std::optional<int64_t> seed;            // fedec synth's --seed, when fleet.json has it.

  // The index of `environment` in `environments`, or -1.
  int EnvironmentIndex(const std::string& environment) const;
};

// Errors name the file and the offending entry: a missing or unparsable fleet.json, a
// robot without id/dir/environment, an environment not in the list, a duplicate id.
StatusOr<FleetManifest> ReadFleetManifest(const std::string& fleet_dir);
// The same from fleet.json's text; `fleet_dir` makes the robots' folders absolute.
StatusOr<FleetManifest> ParseFleetManifest(const std::string& json_text,
                                           const std::string& fleet_dir);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_FLEET_MANIFEST_H_
