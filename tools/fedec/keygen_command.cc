// `fedec keygen --robot NAME --server-keys FILE --out FILE [--force] [--revoke]`:
// issues a robot's pre-shared key: adds it to the server's key file (created if missing)
// and writes the robot's own key file, both mode 0600. --revoke marks the robot revoked
// in the server's key file instead.
#include <cstdio>
#include <string>

#include "common/base/config.h"
#include "common/base/files.h"
#include "fmt/format.h"
#include "proto_bin/key_files.h"
#include "proto_bin/message.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

Status Keygen(const std::string& robot, const std::string& server_keys, const std::string& out,
              bool force, bool revoke) {
  if (!proto::IsValidRobotId(robot)) {
    return InvalidArgumentError(
        fmt::format("--robot '{}': 1-64 characters of A-Z a-z 0-9 . _ -", robot));
  }
  proto::ServerKeys keys;
  if (base::PathExists(server_keys)) {
    ASSIGN_OR_RETURN(keys, proto::ServerKeys::Load(server_keys));
  }
  if (revoke) {
    RETURN_IF_ERROR(keys.Revoke(robot));
    return keys.Save(server_keys);
  }
  if (out.empty()) return InvalidArgumentError("--out is required");
  if (keys.Contains(robot) && !force) {
    return AlreadyExistsError(fmt::format(
        "robot {} already has a key in {}; pass --force to replace it", robot, server_keys));
  }
  proto::RobotKey key{robot, proto::RandomPsk()};
  // The robot's file first: if the server file then fails, no key is half-issued.
  RETURN_IF_ERROR(proto::WriteRobotKeyFile(out, key));
  keys.Set(robot, key.key);
  return keys.Save(server_keys);
}

}  // namespace

int RunKeygen(int argc, char** argv) {
  std::string robot, server_keys, out;
  bool force = false, revoke = false;
  base::ConfigSchema schema("fedec keygen",
                            "Issue a robot's pre-shared key: add it to the server's key file and "
                            "write the robot's key file (both mode 0600).",
                            /*with_config_file=*/false);
  schema.String("robot", &robot, "the robot's name (its --id)");
  schema.String("server_keys", &server_keys, "the server's key file (its --keys), created if missing");
  schema.String("out", &out, "the robot's key file to write (its --key-file)");
  schema.Bool("force", &force, "replace an existing key of this robot");
  schema.Bool("revoke", &revoke, "mark the robot revoked in the server's key file instead");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  if (robot.empty() || server_keys.empty()) {
    std::fprintf(stderr, "fedec keygen: --robot and --server-keys are required\n");
    return 2;
  }
  Status s = Keygen(robot, server_keys, out, force, revoke);
  if (!s.ok()) {
    std::fprintf(stderr, "fedec keygen: %s\n", s.ToString().c_str());
    return 1;
  }
  if (revoke) {
    std::printf("revoked robot %s in %s\n", robot.c_str(), server_keys.c_str());
  } else {
    std::printf("issued a key for robot %s: %s (robot), %s (server)\n", robot.c_str(), out.c_str(),
                server_keys.c_str());
  }
  return 0;
}

}  // namespace fedec::tools
