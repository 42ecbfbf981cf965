#include "tools/experiment/robot_data.h"

#include <cmath>
#include <filesystem>
#include <numeric>
#include <system_error>

#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::experiment {
namespace {

uint64_t RowBytes(const data::Dataset& dataset, size_t row) {
  uint64_t bytes = 0;
  for (int c = 0; c < data::kImageColumns; ++c) {
    std::error_code error;
    const std::string path =
        base::JoinPath(dataset.dir(), dataset.RelativePath(row, static_cast<data::ImageColumn>(c)));
    const uintmax_t size = std::filesystem::file_size(path, error);
    if (!error) bytes += size;
  }
  return bytes;
}

}  // namespace

std::vector<size_t> KeepLeadingRows(const std::vector<size_t>& rows, size_t n, double fraction) {
  const size_t keep =
      n == 0
          ? 0
          : std::max<size_t>(1, static_cast<size_t>(std::ceil(fraction * static_cast<double>(n))));
  std::vector<size_t> kept;
  for (size_t row : rows) {
    if (row < keep) kept.push_back(row);
  }
  return kept;
}

StatusOr<RobotData> LoadRobotData(const FleetManifest& fleet, const FleetMember& member,
                                  embed::Embedder& embedder, const RobotDataOptions& options) {
  RobotData r;
  r.member = member;
  r.environment = fleet.EnvironmentIndex(member.environment);
  data::DatasetOptions dataset_options;
  dataset_options.cache_bytes = options.cache_bytes;
  ASSIGN_OR_RETURN(r.dataset, data::Dataset::Open(member.dir, dataset_options));
  const size_t n = r.dataset->size();
  data::SplitIndices split = data::SplitDataset(*r.dataset, kRobotValFraction, kRobotSplitSeed);
  r.train_rows = KeepLeadingRows(split.train, n, options.data_fraction);
  r.validation_rows = KeepLeadingRows(split.validation, n, options.data_fraction);
  if (r.train_rows.empty() || r.validation_rows.empty()) {
    return InvalidArgumentError(fmt::format(
        "robot {} ({}): {} training and {} validation rows at data fraction {}; each needs "
        "one at least",
        member.id, member.dir, r.train_rows.size(), r.validation_rows.size(),
        options.data_fraction));
  }
  r.train = std::make_unique<data::SubsetSource>(r.dataset.get(), r.train_rows);
  std::vector<size_t> kept(r.train_rows.size() + r.validation_rows.size());
  std::iota(kept.begin(), kept.end(), size_t{0});
  kept = KeepLeadingRows(kept, n, options.data_fraction);
  for (size_t row : kept) r.dataset_bytes += RowBytes(*r.dataset, row);
  data::SubsetSource all_kept(r.dataset.get(), kept);
  StatusOr<std::vector<float>> embedding = embed::MeanEmbedding(all_kept, embedder);
  if (!embedding.ok()) {
    return embedding.status().WithContext(fmt::format("embedding robot {}", member.id));
  }
  r.embedding = std::move(*embedding);
  return r;
}

}  // namespace fedec::experiment
