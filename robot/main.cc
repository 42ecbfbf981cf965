// fedec-robot: the Fed-EC robot daemon (systemd Type=notify).
#include <cstdio>

#include "common/base/config.h"
#include "common/base/log.h"
#include "common/base/service_notifier.h"
#include "common/base/shutdown.h"
#include "robot/robot_config.h"
#include "robot/robot_daemon.h"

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
  if (Status s = base::InstallShutdownHandlers(); !s.ok()) {
    log.Error("{}", s.ToString());
    return 1;
  }
  base::ServiceNotifier notifier(base::Clock::Real());
  StatusOr<std::unique_ptr<robot::RobotDaemon>> daemon =
      robot::RobotDaemon::Start(config, base::Clock::Real());
  if (!daemon.ok()) {
    log.Error("cannot start: {}", daemon.status().ToString());
    return 1;
  }
  if (Status s = (*daemon)->Run(&notifier); !s.ok()) {
    log.Error("stopped on error: {}", s.ToString());
    return 1;
  }
  return 0;
}
