// RobotData: one robot's dataset as the robot daemon sees it, for the experiment: the
// folder opened as a data::Dataset, its train/validation split made exactly as
// fedec-robot makes it (data::SplitDataset, validation fraction and seed of the daemon),
// the training split as a SampleSource, and the robot's mean embedding (the same
// embedder the robots use). Every mode of an experiment trains on `train` and is scored
// on `validation`, so the modes compare on the same rows.
//
// `data_fraction` < 1 keeps only the first ceil(fraction * rows) rows of the folder (the
// split of a kept row does not change: it is decided by the row's path), which keeps
// the robots' relative data sizes while making a quick run quick.
//
// Thread-safety: read-only after LoadRobotData; Get() of the sources is thread-safe.
#ifndef FEDEC_TOOLS_EXPERIMENT_ROBOT_DATA_H_
#define FEDEC_TOOLS_EXPERIMENT_ROBOT_DATA_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/data/dataset.h"
#include "common/data/split.h"
#include "common/embed/embedder.h"
#include "tools/experiment/fleet_manifest.h"

namespace fedec::experiment {

// fedec-robot's validation split (robot_config.h val_fraction and robot_daemon.cc's seed).
inline constexpr double kRobotValFraction = 0.2;
inline constexpr uint64_t kRobotSplitSeed = 7;

struct RobotData {
  FleetMember member;
  int environment = 0;  // Index into FleetManifest::environments.
  std::unique_ptr<data::Dataset> dataset;
  std::vector<size_t> train_rows;
  std::vector<size_t> validation_rows;
  std::unique_ptr<data::SubsetSource> train;  // The rows of train_rows.
  std::vector<float> embedding;               // Mean embedding over the kept rows.
  uint64_t dataset_bytes = 0;  // Bytes of the kept rows' files: what Central uploads.
  // The loss weights every mode is scored with on this robot (Model::SetLossWeights): one
  // fixed weighting for the whole experiment (WayFAST: w_bin over every training robot's
  // training split, set by LoadFleet), so that the modes' losses compare. Empty: none.
  std::vector<float> score_loss_weights;
};

struct RobotDataOptions {
  double data_fraction = 1.0;              // In (0, 1].
  size_t cache_bytes = size_t{256} << 20;  // Decoded samples kept per robot.
};

// Errors: the folder does not open, the kept rows give an empty train or validation
// split, the embedder fails.
StatusOr<RobotData> LoadRobotData(const FleetManifest& fleet, const FleetMember& member,
                                  embed::Embedder& embedder, const RobotDataOptions& options);

// The first ceil(fraction * n) of [0, n) that `rows` holds, in order (at least one row
// of [0, n) is kept when n > 0).
std::vector<size_t> KeepLeadingRows(const std::vector<size_t>& rows, size_t n, double fraction);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_ROBOT_DATA_H_
