#include "common/data/split.h"

#include <algorithm>

#include "common/base/check.h"

namespace fedec::data {
namespace {

// FNV-1a over the key, finished with the splitmix64 mixer so that nearby keys spread.
uint64_t HashKey(const std::string& key, uint64_t seed) {
  uint64_t h = 1469598103934665603ull ^ seed;
  for (unsigned char c : key) {
    h ^= c;
    h *= 1099511628211ull;
  }
  h += 0x9E3779B97F4A7C15ull;
  h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
  h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}

}  // namespace

SubsetSource::SubsetSource(const SampleSource* parent, std::vector<size_t> indices)
    : parent_(parent), indices_(std::move(indices)) {
  for (size_t i : indices_) CHECK_LT(i, parent_->size());
}

StatusOr<Sample> SubsetSource::Get(size_t index) const {
  CHECK_LT(index, indices_.size());
  return parent_->Get(indices_[index]);
}

SplitIndices SplitByKey(const std::vector<std::string>& keys, double validation_fraction,
                        uint64_t seed) {
  CHECK(validation_fraction >= 0.0 && validation_fraction <= 1.0);
  SplitIndices out;
  const double range = 18446744073709551616.0;  // 2^64.
  std::vector<uint64_t> hashes(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    hashes[i] = HashKey(keys[i], seed);
    if (static_cast<double>(hashes[i]) < validation_fraction * range) {
      out.validation.push_back(i);
    } else {
      out.train.push_back(i);
    }
  }
  // Tiny datasets: make sure both sides are non-empty when a fraction strictly inside
  // (0, 1) is asked for, moving the row whose hash is nearest the threshold.
  auto move_one = [&](std::vector<size_t>* from, std::vector<size_t>* to, bool smallest) {
    size_t best = 0;
    for (size_t k = 1; k < from->size(); ++k) {
      bool better = smallest ? hashes[(*from)[k]] < hashes[(*from)[best]]
                             : hashes[(*from)[k]] > hashes[(*from)[best]];
      if (better) best = k;
    }
    to->push_back((*from)[best]);
    from->erase(from->begin() + static_cast<long>(best));
    std::sort(to->begin(), to->end());
  };
  if (keys.size() >= 2 && validation_fraction > 0.0 && validation_fraction < 1.0) {
    if (out.validation.empty()) move_one(&out.train, &out.validation, true);
    if (out.train.empty()) move_one(&out.validation, &out.train, false);
  }
  return out;
}

SplitIndices SplitDataset(const Dataset& dataset, double validation_fraction, uint64_t seed) {
  std::vector<std::string> keys(dataset.size());
  for (size_t i = 0; i < dataset.size(); ++i) {
    keys[i] = dataset.RelativePath(i, ImageColumn::kColor);
  }
  return SplitByKey(keys, validation_fraction, seed);
}

}  // namespace fedec::data
