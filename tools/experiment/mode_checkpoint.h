// A mode checkpoint: one finished training mode of an experiment (its per-round losses,
// bytes, clusters and trained models), saved under OUT/checkpoints/<mode>/ so that
// `fedec experiment --resume` skips the modes an interrupted run already finished. At the
// paper's budget a run takes hours (wayfast-lite: most of a working day on 2 cores), longer
// than a machine may stay up; every mode's seeds are its own (robot_training.h), so a
// resumed run gives the same results as an uninterrupted one.
//
// The folder, written as OUT/checkpoints/<mode>.partial/ and renamed into place, so that a
// crash leaves either the whole checkpoint or none:
//   checkpoint.json  {"format": "fedec-mode-checkpoint/1",
//                     "fingerprint": {...the options that shape training...},
//                     "outcome": {"name", "epochs_per_round", "epochs_total", "val_loss"
//                                 [round][robot], "upload_bytes", "download_bytes",
//                                 "first_round_bytes", "clusters", "seconds"},
//                     "models": N, "join_models": [bool per joiner], "join_clusters": [...]}
//                    (doubles as the shortest text that reads back to the same double)
//   model-000.blob ... model-<N-1>.blob   the mode's models, proto_bin blob files (fp32)
//   join-000.blob ...                     the model handed to joiner j, where join_models[j]
// A checkpoint made under other training options is refused, naming the first option that
// differs, rather than mixed into a run it does not belong to.
//
// Thread-safety: the functions are thread-compatible; one writer per folder.
#ifndef FEDEC_TOOLS_EXPERIMENT_MODE_CHECKPOINT_H_
#define FEDEC_TOOLS_EXPERIMENT_MODE_CHECKPOINT_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "nlohmann/json.hpp"
#include "tools/experiment/experiment.h"

namespace fedec::experiment {

struct ModeCheckpoint {
  ModeOutcome outcome;
  std::vector<tensor::ModelState> models;
  std::vector<std::optional<tensor::ModelState>> join_models;
  std::vector<int> join_clusters;
};

// The options that change what a mode trains to (not threads, paths of output or the
// sweeps), as one JSON object.
nlohmann::json TrainingFingerprint(const ExperimentOptions& options);

// Writes `checkpoint` as `dir` (replacing one that is there).
Status SaveModeCheckpoint(const std::string& dir, const nlohmann::json& fingerprint,
                          const ModeCheckpoint& checkpoint);

// The checkpoint in `dir`; nullopt when there is none. A checkpoint of other options is
// FAILED_PRECONDITION naming the option; an unreadable one names the file.
StatusOr<std::optional<ModeCheckpoint>> LoadModeCheckpoint(const std::string& dir,
                                                           const nlohmann::json& fingerprint);

// Runs `train` for mode `name`, or, when options.resume and OUT/checkpoints/<name> holds
// a checkpoint of these options, returns that instead; what `train` returns is saved.
StatusOr<ModeCheckpoint> CheckpointedMode(const ExperimentOptions& options, const std::string& name,
                                          const std::function<StatusOr<ModeCheckpoint>()>& train);

// OUT/checkpoints.
std::string CheckpointsDir(const ExperimentOptions& options);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_MODE_CHECKPOINT_H_
