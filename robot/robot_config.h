// RobotConfig: every setting of fedec-robot, registered in one table
// (RegisterRobotConfig). deploy/config/fedec-robot.toml documents the same keys; a test
// keeps the two in step.
//
// Thread-safety: a plain value; filled once at startup.
#ifndef FEDEC_ROBOT_ROBOT_CONFIG_H_
#define FEDEC_ROBOT_ROBOT_CONFIG_H_

#include <string>

#include "common/base/config.h"

namespace fedec::robot {

struct RobotConfig {
  std::string id = "robot-1";
  std::string key_file = "/etc/fedec/robot.key";
  std::string server = "127.0.0.1:7070";
  std::string data = "/var/lib/fedec-robot/data";
  std::string state_dir = "/var/lib/fedec-robot";
  std::string model = "wayfast-lite";
  std::string embedder = "imagestats";
  int local_epochs = 2;
  int batch = 16;
  int rounds = 0;  // 0 = run forever.
  double upload_mbps = 12;
  std::string codec = "int8";
  bool join = false;
  int init_seed = 1;
  double learning_rate = 1e-4;
  double val_fraction = 0.2;
  int chunk_kib = 256;
  double topk_density = 0.01;
  double io_timeout_s = 30;
  double refused_retry_initial_s = 10;  // RetryPolicy's first wait after a refusal.
  std::string log_level = "info";
};

void RegisterRobotConfig(base::ConfigSchema& schema, RobotConfig* config);

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_ROBOT_CONFIG_H_
