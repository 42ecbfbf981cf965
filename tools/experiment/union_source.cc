#include "tools/experiment/union_source.h"

#include <algorithm>

#include "common/base/check.h"

namespace fedec::experiment {

UnionSource::UnionSource(std::vector<const data::SampleSource*> parts) : parts_(std::move(parts)) {
  offsets_.push_back(0);
  for (const data::SampleSource* part : parts_) offsets_.push_back(offsets_.back() + part->size());
}

StatusOr<data::Sample> UnionSource::Get(size_t index) const {
  CHECK(index < size());
  // The part k with offsets_[k] <= index < offsets_[k + 1].
  const size_t k = static_cast<size_t>(std::upper_bound(offsets_.begin(), offsets_.end(), index) -
                                       offsets_.begin() - 1);
  return parts_[k]->Get(index - offsets_[k]);
}

}  // namespace fedec::experiment
