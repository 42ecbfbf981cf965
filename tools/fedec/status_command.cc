// `fedec status --server HOST:PORT --key-file FILE [--json PATH]`: the live state of a
// fedec-server (rounds, robots, clusters, bytes), asked over the authenticated protocol
// with any robot's key.
#include <cstdio>
#include <string>
#include <variant>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/net_address.h"
#include "nlohmann/json.hpp"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

StatusOr<std::string> FetchStatus(const std::string& server, const std::string& key_file) {
  ASSIGN_OR_RETURN(base::HostPort address, base::ParseHostPort(server));
  ASSIGN_OR_RETURN(proto::RobotKey key, proto::ReadRobotKeyFile(key_file));
  ASSIGN_OR_RETURN(proto::ClientSession session,
                   proto::ClientSession::Connect(address, key.robot_id, key.key));
  RETURN_IF_ERROR(session.Send(proto::StatusRequest{}));
  while (true) {
    ASSIGN_OR_RETURN(proto::Message reply, session.Receive());
    if (auto* status = std::get_if<proto::StatusReply>(&reply)) return status->json;
    if (auto* error = std::get_if<proto::Error>(&reply)) {
      return UnavailableError("server answered " + proto::ErrorCodeName(error->code) + ": " +
                              error->text);
    }
  }
}

void PrintStatus(const nlohmann::json& status) {
  std::printf("round %d open (%d uploads in); latest closed round %d\n",
              status.value("round", 0), status.value("uploads_in_round", 0),
              status.value("latest_closed_round", 0));
  std::printf("%-20s %8s %10s %16s\n", "robot", "cluster", "last_round", "bytes_received");
  for (const auto& r : status["robots"]) {
    std::string cluster = r["cluster"].is_null() ? "noise" : std::to_string(r["cluster"].get<int>());
    std::printf("%-20s %8s %10lld %16llu\n", r["id"].get<std::string>().c_str(), cluster.c_str(),
                static_cast<long long>(r["last_round"].get<int64_t>()),
                static_cast<unsigned long long>(r["bytes_received"].get<uint64_t>()));
  }
}

}  // namespace

int RunStatus(int argc, char** argv) {
  std::string server = "127.0.0.1:7070";
  std::string key_file = "/etc/fedec/robot.key";
  std::string json_path;
  base::ConfigSchema schema("fedec status", "Show the live state of a fedec-server.",
                            /*with_config_file=*/false);
  schema.String("server", &server, "the server (HOST:PORT)", base::ValidateHostPort)
      .String("key_file", &key_file, "a robot key file the server accepts (fedec keygen)")
      .String("json", &json_path, "also write the status JSON to this file");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  StatusOr<std::string> text = FetchStatus(server, key_file);
  if (!text.ok()) {
    std::fprintf(stderr, "fedec status: asking %s: %s\n", server.c_str(),
                 text.status().ToString().c_str());
    return 1;
  }
  nlohmann::json status = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (status.is_discarded()) {
    std::fprintf(stderr, "fedec status: the server sent malformed JSON\n");
    return 1;
  }
  PrintStatus(status);
  if (!json_path.empty()) {
    if (Status s = base::WriteFileAtomically(json_path, status.dump(2) + "\n"); !s.ok()) {
      std::fprintf(stderr, "fedec status: %s\n", s.ToString().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace fedec::tools
