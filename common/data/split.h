// Deterministic train/validation split of a dataset, and SubsetSource, a view of some
// rows of another SampleSource.
//
// A row goes to validation when a 64-bit hash of (seed, its colour image's relative path)
// falls below validation_fraction of the hash range. The split of a row therefore never
// changes when a robot's dataset grows or is re-ordered, which keeps validation losses
// comparable across rounds; the validation share is validation_fraction up to sampling
// noise (at least one row each side when the dataset has two rows or more).
//
// Thread-safety: SubsetSource is as thread-safe as its parent.
#ifndef FEDEC_COMMON_DATA_SPLIT_H_
#define FEDEC_COMMON_DATA_SPLIT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/data/dataset.h"
#include "common/data/sample.h"

namespace fedec::data {

class SubsetSource final : public SampleSource {
 public:
  // `parent` must outlive this view. REQUIRES: every index < parent.size().
  SubsetSource(const SampleSource* parent, std::vector<size_t> indices);
  size_t size() const override { return indices_.size(); }
  StatusOr<Sample> Get(size_t index) const override;
  const std::vector<size_t>& indices() const { return indices_; }

 private:
  const SampleSource* parent_;
  std::vector<size_t> indices_;
};

struct SplitIndices {
  std::vector<size_t> train;
  std::vector<size_t> validation;
};

// Splits rows named by `keys` (one stable key per row). REQUIRES: 0 <= fraction <= 1.
SplitIndices SplitByKey(const std::vector<std::string>& keys, double validation_fraction,
                        uint64_t seed);
// Splits a dataset by the relative paths of its colour images.
SplitIndices SplitDataset(const Dataset& dataset, double validation_fraction, uint64_t seed);

}  // namespace fedec::data

#endif  // FEDEC_COMMON_DATA_SPLIT_H_
