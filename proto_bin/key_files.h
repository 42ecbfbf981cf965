// Key files: the robots' pre-shared keys on disk (PROTOCOL.md §4.1), both TOML, mode 0600.
//
// A robot's own key file:            The server's key file (one table per robot):
//   robot = "r1"                       [robots.r1]
//   key = "<64 hex digits>"            key = "<64 hex digits>"
//                                      revoked = false
//
// Loading refuses a file that group or others may read (PERMISSION_DENIED), as ssh does,
// since a readable key lets anyone impersonate the robot. Saving goes through
// base::WriteFileAtomically with mode 0600.
//
// Thread-safety: ServerKeys is a value; concurrent const use is safe.
#ifndef FEDEC_PROTO_BIN_KEY_FILES_H_
#define FEDEC_PROTO_BIN_KEY_FILES_H_

#include <map>
#include <string>

#include "common/base/statusor.h"
#include "proto_bin/handshake.h"

namespace fedec::proto {

struct RobotKey {
  std::string robot_id;
  Psk key{};
};

StatusOr<RobotKey> ReadRobotKeyFile(const std::string& path);
Status WriteRobotKeyFile(const std::string& path, const RobotKey& key);

class ServerKeys {
 public:
  struct Entry {
    Psk key{};
    bool revoked = false;
  };

  // Loads `path`; a missing file is NOT_FOUND.
  static StatusOr<ServerKeys> Load(const std::string& path);
  Status Save(const std::string& path) const;

  // The key of a robot that may connect: NOT_FOUND for an unknown robot,
  // PERMISSION_DENIED for a revoked one.
  StatusOr<Psk> Lookup(const std::string& robot_id) const;

  // Adds or replaces a robot's key (un-revoking it).
  void Set(const std::string& robot_id, const Psk& key);
  // NOT_FOUND if the robot has no key.
  Status Revoke(const std::string& robot_id);
  bool Contains(const std::string& robot_id) const { return entries_.count(robot_id) > 0; }
  const std::map<std::string, Entry>& entries() const { return entries_; }

  std::string ToToml() const;

 private:
  std::map<std::string, Entry> entries_;
};

std::string KeyToHex(const Psk& key);
StatusOr<Psk> KeyFromHex(const std::string& hex);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_KEY_FILES_H_
