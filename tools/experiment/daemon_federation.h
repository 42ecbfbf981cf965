// RunDaemonFederation: FedAvg or Fed-EC through the real daemons over loopback (the
// `--transport tcp` of fedec experiment), driven round by round:
//   - a fedec-server process (the run's server configuration: its clustering, eps and
//     min_pts; a free loopback port; a fresh key for every robot; no metrics endpoint);
//   - per round r, one fedec-robot process per training robot, started with
//     `--rounds r` on the robot's own state folder, data folder and key, as
//     deploy/demo.sh starts them: it resumes from its state (model, delta base, top-k
//     residual), trains, uploads, installs its cluster model, saves and exits. The
//     experiment waits for all of them, asks the server for its status (bytes received
//     and cluster of every robot), reads each robot's model from its state folder and
//     scores it on the robot's validation split with the same code as the inproc mode;
//   - after the last round, one `fedec-robot --join` per joining robot; the model it
//     installed is read from its state folder, its cluster from its log.
// The daemons get the experiment's settings (init seed, E, batch, learning rate, codec,
// top-k density, embedder, validation share), so a round of a daemon is the round the
// inproc mode simulates (robot_training.h, federated_run.h): same data rows and split,
// same per-round training seed (rounds_done * 1000 + 7), same update encoding. With
// --data-fraction < 1 each robot gets a folder of its kept rows (subset_folder.h).
//
// Thread-safety: not thread-safe; blocks the calling thread while the daemons run.
#ifndef FEDEC_TOOLS_EXPERIMENT_DAEMON_FEDERATION_H_
#define FEDEC_TOOLS_EXPERIMENT_DAEMON_FEDERATION_H_

#include <chrono>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/models/presets.h"
#include "server/server_config.h"
#include "tools/experiment/federated_run.h"
#include "tools/experiment/robot_data.h"

namespace fedec::experiment {

struct DaemonFederationOptions {
  server::ServerConfig server;  // state_dir, model, robots, clustering, eps, min_pts.
  std::string server_binary;    // Empty: FindSiblingBinary.
  std::string robot_binary;     // Empty: FindSiblingBinary.
  std::string work_dir;         // Keys, robots' state and data folders, logs (created).
  double upload_mbps = 12;      // 0: unthrottled.
  std::string embedder = "imagestats";
  bool subset_data = false;  // The robots keep fewer rows than their folders hold.
  std::chrono::seconds round_timeout{3600};  // One round of every robot, or a join.
};

// REQUIRES: robots non-empty; options.server.expected_robots == robots.size().
// Errors name the daemon that failed and quote the end of its log.
StatusOr<FederatedResult> RunDaemonFederation(const std::vector<const RobotData*>& robots,
                                              const std::vector<const RobotData*>& joiners,
                                              const models::PresetInfo& preset,
                                              const FederatedOptions& fl,
                                              const DaemonFederationOptions& options);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_DAEMON_FEDERATION_H_
