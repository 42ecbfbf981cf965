// fedec-robot: the Fed-EC robot daemon.
#include <cstdio>

#include "common/base/config.h"
#include "common/base/log.h"
#include "robot/robot_config.h"

int main(int argc, char** argv) {
  using namespace fedec;
  robot::RobotConfig config;
  base::ConfigSchema schema("fedec-robot",
                            "The Fed-EC robot daemon: trains the navigation model on this "
                            "robot's data and federates it with fedec-server.");
  robot::RegisterRobotConfig(schema, &config);
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "fedec-robot: %s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  base::InitLogging("fedec-robot", *base::ParseLogLevel(config.log_level));
  base::Logger log = base::Logger().With("robot", config.id);
  log.Error("configuration is valid, but the training loop is not built yet; nothing to run");
  return 1;
}
