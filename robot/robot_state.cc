#include "robot/robot_state.h"

#include "common/base/files.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_file.h"

namespace fedec::robot {
namespace {

constexpr char kStateFile[] = "state.json";

StatusOr<std::optional<tensor::ModelState>> LoadOptionalModel(const std::string& path) {
  if (!base::PathExists(path)) return std::optional<tensor::ModelState>();
  ASSIGN_OR_RETURN(tensor::ModelState state, proto::ReadBlobFile(path));
  return std::optional<tensor::ModelState>(std::move(state));
}

Status SaveOptionalModel(const std::string& path, const std::optional<tensor::ModelState>& m) {
  if (!m) return OkStatus();
  proto::BlobEncodeOptions lossless;
  lossless.zlib_level = 1;
  return proto::WriteBlobFile(path, *m, proto::BlobKind::kFull, 0, lossless);
}

}  // namespace

StatusOr<RobotState> LoadRobotState(const std::string& dir) {
  RobotState state;
  const std::string state_path = base::JoinPath(dir, kStateFile);
  if (!base::PathExists(state_path)) return state;
  ASSIGN_OR_RETURN(std::string text, base::ReadFileCapped(state_path, 16 << 20));
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return DataLossError(fmt::format("robot state {} is not valid JSON", state_path));
  }
  try {
    state.last_closed_round = j.at("last_closed_round").get<int64_t>();
    state.base_round = j.at("base_round").get<int64_t>();
    state.rounds_done = j.at("rounds_done").get<int64_t>();
    if (j.contains("pending") && !j["pending"].is_null()) {
      PendingUpload p;
      p.round = j["pending"].at("round").get<int64_t>();
      p.num_samples = j["pending"].at("num_samples").get<int64_t>();
      p.embedding = j["pending"].at("embedding").get<std::vector<float>>();
      ASSIGN_OR_RETURN(p.blob, base::ReadFile(base::JoinPath(dir, "pending.blob")));
      state.pending = std::move(p);
    }
  } catch (const nlohmann::json::exception& e) {
    return DataLossError(fmt::format("robot state {}: {}", state_path, e.what()));
  }
  ASSIGN_OR_RETURN(state.model, LoadOptionalModel(base::JoinPath(dir, "model.blob")));
  ASSIGN_OR_RETURN(state.base, LoadOptionalModel(base::JoinPath(dir, "base.blob")));
  ASSIGN_OR_RETURN(state.residual, LoadOptionalModel(base::JoinPath(dir, "residual.blob")));
  return state;
}

Status SaveRobotState(const std::string& dir, const RobotState& state) {
  RETURN_IF_ERROR(base::MakeDirectories(dir, 0700));
  RETURN_IF_ERROR(SaveOptionalModel(base::JoinPath(dir, "model.blob"), state.model));
  RETURN_IF_ERROR(SaveOptionalModel(base::JoinPath(dir, "base.blob"), state.base));
  RETURN_IF_ERROR(SaveOptionalModel(base::JoinPath(dir, "residual.blob"), state.residual));
  nlohmann::json j = {{"last_closed_round", state.last_closed_round},
                      {"base_round", state.base_round},
                      {"rounds_done", state.rounds_done},
                      {"pending", nullptr}};
  if (state.pending) {
    RETURN_IF_ERROR(base::WriteFileAtomically(base::JoinPath(dir, "pending.blob"),
                                              state.pending->blob, 0600));
    j["pending"] = {{"round", state.pending->round},
                    {"num_samples", state.pending->num_samples},
                    {"embedding", state.pending->embedding}};
  }
  return base::WriteFileAtomically(base::JoinPath(dir, kStateFile), j.dump(), 0600);
}

}  // namespace fedec::robot
