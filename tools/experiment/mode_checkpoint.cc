// Mode checkpoints (mode_checkpoint.h): the folder's JSON and blob files.
#include "tools/experiment/mode_checkpoint.h"

#include <filesystem>
#include <system_error>

#include "common/base/files.h"
#include "fmt/format.h"
#include "proto_bin/blob_file.h"

namespace fedec::experiment {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr char kFormat[] = "fedec-mode-checkpoint/1";

std::string BlobName(const char* what, size_t i) { return fmt::format("{}-{:03d}.blob", what, i); }

json OutcomeJson(const ModeOutcome& m) {
  return {{"name", m.name},
          {"epochs_per_round", m.epochs_per_round},
          {"epochs_total", m.epochs_total},
          {"val_loss", m.val_loss},
          {"upload_bytes", m.upload_bytes},
          {"download_bytes", m.download_bytes},
          {"first_round_bytes", m.first_round_bytes},
          {"clusters", m.clusters},
          {"seconds", m.seconds}};
}

ModeOutcome OutcomeFromJson(const json& j) {
  ModeOutcome m;
  m.name = j.at("name").get<std::string>();
  m.epochs_per_round = j.at("epochs_per_round").get<int>();
  m.epochs_total = j.at("epochs_total").get<int>();
  m.val_loss = j.at("val_loss").get<std::vector<std::vector<double>>>();
  m.upload_bytes = j.at("upload_bytes").get<std::vector<uint64_t>>();
  m.download_bytes = j.at("download_bytes").get<std::vector<uint64_t>>();
  m.first_round_bytes = j.at("first_round_bytes").get<std::vector<uint64_t>>();
  m.clusters = j.at("clusters").get<std::vector<int>>();
  m.seconds = j.at("seconds").get<double>();
  return m;
}

// The first key whose value differs between the two fingerprints, or "".
std::string FirstDifference(const json& saved, const json& wanted) {
  for (const auto& [key, value] : wanted.items()) {
    if (!saved.contains(key) || saved.at(key) != value) return key;
  }
  for (const auto& [key, value] : saved.items()) {
    if (!wanted.contains(key)) return key;
  }
  return "";
}

Status WriteFolder(const std::string& dir, const json& fingerprint, const ModeCheckpoint& c) {
  RETURN_IF_ERROR(base::MakeDirectories(dir));
  json join_models = json::array();
  for (size_t j = 0; j < c.join_models.size(); ++j) {
    join_models.push_back(c.join_models[j].has_value());
    if (c.join_models[j]) {
      RETURN_IF_ERROR(
          proto::WriteBlobFile(base::JoinPath(dir, BlobName("join", j)), *c.join_models[j]));
    }
  }
  for (size_t i = 0; i < c.models.size(); ++i) {
    RETURN_IF_ERROR(proto::WriteBlobFile(base::JoinPath(dir, BlobName("model", i)), c.models[i]));
  }
  const json j = {{"format", kFormat},
                  {"fingerprint", fingerprint},
                  {"outcome", OutcomeJson(c.outcome)},
                  {"models", c.models.size()},
                  {"join_models", join_models},
                  {"join_clusters", c.join_clusters}};
  return base::WriteFileAtomically(base::JoinPath(dir, "checkpoint.json"), j.dump(1) + "\n");
}

StatusOr<ModeCheckpoint> ReadFolder(const std::string& dir, const json& j) {
  ModeCheckpoint c;
  try {
    c.outcome = OutcomeFromJson(j.at("outcome"));
    const size_t models = j.at("models").get<size_t>();
    for (size_t i = 0; i < models; ++i) {
      ASSIGN_OR_RETURN(tensor::ModelState m,
                       proto::ReadBlobFile(base::JoinPath(dir, BlobName("model", i))));
      c.models.push_back(std::move(m));
    }
    const std::vector<bool> join = j.at("join_models").get<std::vector<bool>>();
    for (size_t k = 0; k < join.size(); ++k) {
      if (!join[k]) {
        c.join_models.emplace_back(std::nullopt);
        continue;
      }
      ASSIGN_OR_RETURN(tensor::ModelState m,
                       proto::ReadBlobFile(base::JoinPath(dir, BlobName("join", k))));
      c.join_models.emplace_back(std::move(m));
    }
    c.join_clusters = j.at("join_clusters").get<std::vector<int>>();
  } catch (const json::exception& e) {
    return DataLossError(fmt::format("reading {}/checkpoint.json: {}", dir, e.what()));
  }
  if (c.outcome.val_loss.empty()) {
    return DataLossError(fmt::format("reading {}/checkpoint.json: no rounds of val_loss", dir));
  }
  return c;
}

}  // namespace

json TrainingFingerprint(const ExperimentOptions& o) {
  return {{"budget", o.budget},
          {"data", o.data_dir},
          {"model", o.model},
          {"rounds", o.rounds},
          {"local_epochs", o.local_epochs},
          {"transport", o.transport},
          {"seed", o.seed},
          {"codec", o.codec},
          {"topk_density", o.topk_density},
          {"batch", o.train.batch},
          {"learning_rate", o.train.learning_rate},
          {"data_fraction", o.data_fraction},
          {"embedder", o.embedder},
          {"eps", o.eps},
          {"min_pts", o.min_pts},
          {"score_loss_weights", o.score_loss_weights},
          {"ifca_models", o.ifca_models},
          {"cfl_warmup_rounds", o.cfl_warmup_rounds},
          {"cfl_split_ratio", o.cfl_split_ratio}};
}

std::string CheckpointsDir(const ExperimentOptions& options) {
  return base::JoinPath(options.out_dir, "checkpoints");
}

Status SaveModeCheckpoint(const std::string& dir, const json& fingerprint,
                          const ModeCheckpoint& checkpoint) {
  const std::string partial = dir + ".partial";
  std::error_code error;
  fs::remove_all(partial, error);
  Status written = WriteFolder(partial, fingerprint, checkpoint);
  if (!written.ok()) return written.WithContext("saving the checkpoint " + dir);
  fs::remove_all(dir, error);
  fs::rename(partial, dir, error);
  if (error) {
    return InternalError(
        fmt::format("saving the checkpoint: renaming {} to {}: {}", partial, dir, error.message()));
  }
  return base::FsyncDirectory(base::DirName(dir));
}

StatusOr<std::optional<ModeCheckpoint>> LoadModeCheckpoint(const std::string& dir,
                                                           const json& fingerprint) {
  const std::string path = base::JoinPath(dir, "checkpoint.json");
  if (!base::PathExists(path)) return std::optional<ModeCheckpoint>();
  ASSIGN_OR_RETURN(std::string text, base::ReadFile(path));
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || j.value("format", "") != kFormat) {
    return DataLossError(fmt::format("reading {}: not a {} file", path, kFormat));
  }
  const std::string differs = FirstDifference(j.value("fingerprint", json::object()), fingerprint);
  if (!differs.empty()) {
    const json saved = j["fingerprint"].value(differs, json(nullptr));
    const json wanted = fingerprint.value(differs, json(nullptr));
    return FailedPreconditionError(fmt::format(
        "resuming from {}: it was trained with {} = {}, this run has {} = {} (remove the folder "
        "or run without --resume)",
        dir, differs, saved.dump(), differs, wanted.dump()));
  }
  ASSIGN_OR_RETURN(ModeCheckpoint c, ReadFolder(dir, j));
  return std::optional<ModeCheckpoint>(std::move(c));
}

StatusOr<ModeCheckpoint> CheckpointedMode(const ExperimentOptions& options, const std::string& name,
                                          const std::function<StatusOr<ModeCheckpoint>()>& train) {
  const std::string dir = base::JoinPath(CheckpointsDir(options), name);
  const json fingerprint = TrainingFingerprint(options);
  if (options.resume) {
    ASSIGN_OR_RETURN(std::optional<ModeCheckpoint> saved, LoadModeCheckpoint(dir, fingerprint));
    if (saved) {
      if (options.progress) {
        options.progress(fmt::format("[resume] {}: from {} (trained in {:.0f} s)", name, dir,
                                     saved->outcome.seconds));
      }
      return std::move(*saved);
    }
  }
  ASSIGN_OR_RETURN(ModeCheckpoint made, train());
  RETURN_IF_ERROR(SaveModeCheckpoint(dir, fingerprint, made));
  return made;
}

}  // namespace fedec::experiment
