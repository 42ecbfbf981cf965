#include "tools/experiment/fleet_manifest.h"

#include <algorithm>
#include <set>

#include "common/base/files.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/message.h"

namespace fedec::experiment {
namespace {

StatusOr<std::string> StringField(const nlohmann::json& robot, const char* name, size_t index) {
  auto it = robot.find(name);
  if (it == robot.end() || !it->is_string() || it->get<std::string>().empty()) {
    return InvalidArgumentError(fmt::format("robot #{} has no string field '{}'", index + 1, name));
  }
  return it->get<std::string>();
}

StatusOr<FleetMember> ParseMember(const nlohmann::json& robot, size_t index,
                                  const FleetManifest& fleet) {
  if (!robot.is_object()) {
    return InvalidArgumentError(fmt::format("robot #{} is not an object", index + 1));
  }
  FleetMember m;
  ASSIGN_OR_RETURN(m.id, StringField(robot, "id", index));
  if (!proto::IsValidRobotId(m.id)) {
    return InvalidArgumentError(
        fmt::format("robot #{}: '{}' is not a valid robot id", index + 1, m.id));
  }
  ASSIGN_OR_RETURN(std::string dir, StringField(robot, "dir", index));
  m.dir = dir.front() == '/' ? dir : base::JoinPath(fleet.dir, dir);
  ASSIGN_OR_RETURN(m.environment, StringField(robot, "environment", index));
  if (fleet.EnvironmentIndex(m.environment) < 0) {
    return InvalidArgumentError(
        fmt::format("robot {}: environment '{}' is not listed in "
                    "'environments'",
                    m.id, m.environment));
  }
  auto joins = robot.find("joins_later");
  m.joins_later = joins != robot.end() && joins->is_boolean() && joins->get<bool>();
  return m;
}

}  // namespace

int FleetManifest::EnvironmentIndex(const std::string& environment) const {
  auto it = std::find(environments.begin(), environments.end(), environment);
  return it == environments.end() ? -1 : static_cast<int>(it - environments.begin());
}

StatusOr<FleetManifest> ParseFleetManifest(const std::string& json_text,
                                           const std::string& fleet_dir) {
  nlohmann::json j = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return InvalidArgumentError("fleet.json is not a JSON object");
  }
  FleetManifest fleet;
  fleet.dir = fleet_dir;
  if (auto seed = j.find("seed"); seed != j.end() && seed->is_number_integer()) {
    fleet.seed = seed->get<int64_t>();
  }
  auto envs = j.find("environments");
  auto robots = j.find("robots");
  if (envs == j.end() || !envs->is_array() || robots == j.end() || !robots->is_array()) {
    return InvalidArgumentError("fleet.json needs the arrays 'environments' and 'robots'");
  }
  for (const auto& e : *envs) {
    if (!e.is_string()) return InvalidArgumentError("fleet.json: an environment is not a string");
    fleet.environments.push_back(e.get<std::string>());
  }
  std::set<std::string> ids;
  for (size_t i = 0; i < robots->size(); ++i) {
    ASSIGN_OR_RETURN(FleetMember m, ParseMember((*robots)[i], i, fleet));
    if (!ids.insert(m.id).second) {
      return InvalidArgumentError(fmt::format("fleet.json: robot id {} appears twice", m.id));
    }
    fleet.robots.push_back(std::move(m));
  }
  if (fleet.robots.empty()) return InvalidArgumentError("fleet.json lists no robot");
  return fleet;
}

StatusOr<FleetManifest> ReadFleetManifest(const std::string& fleet_dir) {
  const std::string path = base::JoinPath(fleet_dir, "fleet.json");
  ASSIGN_OR_RETURN(std::string text, base::ReadFile(path));
  StatusOr<FleetManifest> fleet = ParseFleetManifest(text, fleet_dir);
  if (!fleet.ok()) return fleet.status().WithContext("reading " + path);
  return fleet;
}

}  // namespace fedec::experiment
