#include "proto_bin/key_files.h"

#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sstream>

#include "common/base/files.h"
#include "fmt/format.h"
#include "proto_bin/message.h"
#include "toml++/toml.h"

namespace fedec::proto {
namespace {

constexpr uint64_t kMaxKeyFileBytes = 4 * 1024 * 1024;

// RELIABILITY.md D8: a key file must be readable by its owner only, and that owner must be
// the user this process runs as (the service user) or root (who can read it anyway).
// Another owner could chmod it open or swap the key at any time. Under systemd the keys
// arrive through LoadCredential= (deploy/systemd), which hands the service a copy owned
// by its (dynamic) user, mode 0400.
Status CheckPrivate(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return ErrnoToStatus(errno, fmt::format("stat of {}", path));
  if ((st.st_mode & 077) != 0) {
    return PermissionDeniedError(fmt::format(
        "key file {} has mode {:04o}: group or others can read it; chmod 600 it", path,
        st.st_mode & 07777));
  }
  const uid_t self = geteuid();
  if (st.st_uid != self && st.st_uid != 0) {
    return PermissionDeniedError(fmt::format(
        "key file {} is owned by uid {}, not by the service user (uid {}) or root; chown it",
        path, st.st_uid, self));
  }
  return OkStatus();
}

StatusOr<toml::table> ParseKeyFile(const std::string& path) {
  if (!base::PathExists(path)) return NotFoundError(fmt::format("key file {} does not exist", path));
  RETURN_IF_ERROR(CheckPrivate(path));
  ASSIGN_OR_RETURN(std::string text, base::ReadFileCapped(path, kMaxKeyFileBytes));
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    return InvalidArgumentError(fmt::format("key file {}: {}", path, e.description()));
  }
}

std::string TomlQuote(const std::string& s) {
  std::ostringstream os;
  os << toml::value<std::string>(s);
  return os.str();
}

}  // namespace

std::string KeyToHex(const Psk& key) {
  char hex[65];
  sodium_bin2hex(hex, sizeof(hex), key.data(), key.size());
  return std::string(hex, 64);
}

StatusOr<Psk> KeyFromHex(const std::string& hex) {
  Psk key{};
  size_t len = 0;
  if (hex.size() != 64 ||
      sodium_hex2bin(key.data(), key.size(), hex.data(), hex.size(), nullptr, &len, nullptr) != 0 ||
      len != 32) {
    return InvalidArgumentError("key is not 64 hexadecimal digits");
  }
  return key;
}

StatusOr<RobotKey> ReadRobotKeyFile(const std::string& path) {
  ASSIGN_OR_RETURN(toml::table t, ParseKeyFile(path));
  RobotKey out;
  auto robot = t["robot"].value<std::string>();
  auto key = t["key"].value<std::string>();
  if (!robot || !IsValidRobotId(*robot)) {
    return InvalidArgumentError(fmt::format("key file {}: 'robot' missing or not a valid id", path));
  }
  if (!key) return InvalidArgumentError(fmt::format("key file {}: 'key' missing", path));
  StatusOr<Psk> psk = KeyFromHex(*key);
  if (!psk.ok()) return psk.status().WithContext(fmt::format("key file {}", path));
  out.robot_id = *robot;
  out.key = *psk;
  return out;
}

Status WriteRobotKeyFile(const std::string& path, const RobotKey& key) {
  std::string text = fmt::format(
      "# fedec robot key: keep secret (mode 0600). Written by `fedec keygen`.\n"
      "robot = {}\nkey = \"{}\"\n",
      TomlQuote(key.robot_id), KeyToHex(key.key));
  return base::WriteFileAtomically(path, text, 0600);
}

StatusOr<ServerKeys> ServerKeys::Load(const std::string& path) {
  ASSIGN_OR_RETURN(toml::table t, ParseKeyFile(path));
  ServerKeys keys;
  const toml::table* robots = t["robots"].as_table();
  if (robots == nullptr) return keys;
  for (const auto& [name, node] : *robots) {
    const std::string id(name.str());
    const toml::table* entry = node.as_table();
    if (!IsValidRobotId(id) || entry == nullptr) {
      return InvalidArgumentError(fmt::format("key file {}: bad robot entry '{}'", path, id));
    }
    auto hex = (*entry)["key"].value<std::string>();
    if (!hex) return InvalidArgumentError(fmt::format("key file {}: robot {} has no key", path, id));
    StatusOr<Psk> psk = KeyFromHex(*hex);
    if (!psk.ok()) return psk.status().WithContext(fmt::format("key file {}: robot {}", path, id));
    keys.entries_[id] = Entry{*psk, (*entry)["revoked"].value_or(false)};
  }
  return keys;
}

Status ServerKeys::Save(const std::string& path) const {
  return base::WriteFileAtomically(path, ToToml(), 0600);
}

StatusOr<Psk> ServerKeys::Lookup(const std::string& robot_id) const {
  auto it = entries_.find(robot_id);
  if (it == entries_.end()) return NotFoundError(fmt::format("robot {} has no key", robot_id));
  if (it->second.revoked) {
    return PermissionDeniedError(fmt::format("robot {}'s key is revoked", robot_id));
  }
  return it->second.key;
}

void ServerKeys::Set(const std::string& robot_id, const Psk& key) {
  entries_[robot_id] = Entry{key, false};
}

Status ServerKeys::Revoke(const std::string& robot_id) {
  auto it = entries_.find(robot_id);
  if (it == entries_.end()) return NotFoundError(fmt::format("robot {} has no key", robot_id));
  it->second.revoked = true;
  return OkStatus();
}

std::string ServerKeys::ToToml() const {
  std::string out =
      "# fedec server key file: one table per robot (mode 0600). Managed by `fedec keygen`;\n"
      "# set revoked = true to refuse a robot.\n";
  for (const auto& [id, e] : entries_) {
    out += fmt::format("\n[robots.{}]\nkey = \"{}\"\nrevoked = {}\n", TomlQuote(id), KeyToHex(e.key),
                       e.revoked ? "true" : "false");
  }
  return out;
}

}  // namespace fedec::proto
