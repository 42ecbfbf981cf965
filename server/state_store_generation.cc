// StateStore: round results recorded as atomic generations (see state_store.h).
#include <set>

#include "common/base/files.h"
#include "fmt/format.h"
#include "server/state_store.h"
#include "server/state_store_sql.h"

namespace fedec::server {
namespace {

Status CheckResult(const RoundResult& result) {
  std::set<int> ids;
  for (const RoundResult::Cluster& c : result.clusters) {
    if (c.cluster_id < 0 || !ids.insert(c.cluster_id).second) {
      return InvalidArgumentError(fmt::format(
          "round {} result: cluster id {} is negative or repeated", result.round,
          c.cluster_id));
    }
  }
  std::set<std::string> robots;
  for (const RoundResult::Assignment& a : result.assignments) {
    if (!robots.insert(a.robot_id).second) {
      return InvalidArgumentError(fmt::format("round {} result: robot {} is assigned twice",
                                              result.round, a.robot_id));
    }
    if (a.cluster_id && !ids.count(*a.cluster_id)) {
      return InvalidArgumentError(fmt::format(
          "round {} result: robot {} is assigned to cluster {}, which has no model",
          result.round, a.robot_id, *a.cluster_id));
    }
  }
  return OkStatus();
}

std::string ClusterPath(const std::string& dir, int64_t generation, int cluster_id) {
  return fmt::format("{}/generations/{}/{}.blob", dir, generation, cluster_id);
}

}  // namespace

StatusOr<int64_t> StateStore::RecordGeneration(const RoundResult& result) {
  RETURN_IF_ERROR(CheckResult(result));
  ASSIGN_OR_RETURN(RoundStatus status, GetRoundStatus(result.round));
  if (status == RoundStatus::kAggregated || status == RoundStatus::kSkipped) {
    return AlreadyExistsError(fmt::format("round {} is already {}", result.round,
                                          RoundStatusName(status)));
  }
  sql::Statement next(db_, "SELECT COALESCE(MAX(id), 0) + 1 FROM generations");
  ASSIGN_OR_RETURN(bool row, next.Step());
  if (!row) return InternalError("state: no next generation id");
  const int64_t id = next.Int(0);
  const std::string gen_dir = fmt::format("{}/generations/{}", dir_, id);
  RETURN_IF_ERROR(base::MakeDirectories(gen_dir, 0700));
  RETURN_IF_ERROR(SyncDirectory(base::JoinPath(dir_, "generations")));
  for (const RoundResult::Cluster& c : result.clusters) {
    RETURN_IF_ERROR(WriteFileDurably(ClusterPath(dir_, id, c.cluster_id), c.model_blob));
    CrashPoint("generation_blob_written");
  }
  CrashPoint("generation_blobs_done");

  // The one transaction that makes the generation exist.
  sql::Transaction tx(db_);
  RETURN_IF_ERROR(tx.begun());
  RETURN_IF_ERROR(sql::Statement(db_, "INSERT INTO generations(id, round) VALUES(?, ?)")
                      .Bind(1, id)
                      .Bind(2, result.round)
                      .Run());
  for (const RoundResult::Cluster& c : result.clusters) {
    const Sha256 sha = proto::Sha256Of(c.model_blob);
    RETURN_IF_ERROR(sql::Statement(db_, "INSERT INTO generation_clusters VALUES(?, ?, ?, ?)")
                        .Bind(1, id)
                        .Bind(2, c.cluster_id)
                        .Bind(3, static_cast<int64_t>(c.model_blob.size()))
                        .BindBlob(4, sha.data(), sha.size())
                        .Run());
  }
  for (const RoundResult::Assignment& a : result.assignments) {
    sql::Statement st(db_, "INSERT INTO generation_assignments VALUES(?, ?, ?)");
    st.Bind(1, id).BindText(2, a.robot_id);
    if (a.cluster_id) st.Bind(3, *a.cluster_id);
    else st.BindNull(3);
    RETURN_IF_ERROR(st.Run());
  }
  RETURN_IF_ERROR(sql::Statement(db_, "UPDATE rounds SET status = 'aggregated' WHERE round = ?")
                      .Bind(1, result.round)
                      .Run());
  RETURN_IF_ERROR(tx.Commit());
  return id;
}

StatusOr<std::optional<GenerationInfo>> StateStore::LatestGeneration() {
  sql::Statement latest(db_, "SELECT id, round FROM generations ORDER BY id DESC LIMIT 1");
  ASSIGN_OR_RETURN(bool found, latest.Step());
  if (!found) return std::optional<GenerationInfo>();
  GenerationInfo info;
  info.generation = latest.Int(0);
  info.round = latest.Int(1);
  sql::Statement clusters(
      db_, "SELECT cluster FROM generation_clusters WHERE generation = ? ORDER BY cluster");
  clusters.Bind(1, info.generation);
  while (true) {
    ASSIGN_OR_RETURN(bool row, clusters.Step());
    if (!row) break;
    info.cluster_ids.push_back(static_cast<int>(clusters.Int(0)));
  }
  sql::Statement assigned(db_,
                          "SELECT robot, cluster FROM generation_assignments "
                          "WHERE generation = ? ORDER BY robot");
  assigned.Bind(1, info.generation);
  while (true) {
    ASSIGN_OR_RETURN(bool row, assigned.Step());
    if (!row) break;
    RoundResult::Assignment a{assigned.Text(0), std::nullopt};
    if (!assigned.IsNull(1)) a.cluster_id = static_cast<int>(assigned.Int(1));
    info.assignments.push_back(std::move(a));
  }
  return std::optional<GenerationInfo>(std::move(info));
}

StatusOr<std::string> StateStore::ReadClusterModel(int64_t generation, int cluster_id) {
  sql::Statement st(db_,
                    "SELECT bytes, sha256 FROM generation_clusters "
                    "WHERE generation = ? AND cluster = ?");
  ASSIGN_OR_RETURN(bool found, st.Bind(1, generation).Bind(2, cluster_id).Step());
  if (!found) {
    return NotFoundError(fmt::format("generation {} has no cluster {}", generation,
                                     cluster_id));
  }
  const std::string path = ClusterPath(dir_, generation, cluster_id);
  ASSIGN_OR_RETURN(std::string bytes,
                   base::ReadFileCapped(path, static_cast<uint64_t>(st.Int(0))));
  const Sha256 sha = proto::Sha256Of(bytes);
  if (static_cast<int64_t>(bytes.size()) != st.Int(0) ||
      std::string(sha.begin(), sha.end()) != st.Blob(1)) {
    return DataLossError(fmt::format("{}: contents do not match generation {}", path,
                                     generation));
  }
  return bytes;
}

}  // namespace fedec::server
