// SampleCache: a least-recently-used cache of decoded samples with a byte budget, so that
// a dataset reader's memory is bounded by the budget and not by the dataset.
//
// A sample's cost is the sum of its images' pixel bytes. A sample larger than the whole
// budget is not cached. A budget of 0 disables caching.
//
// Thread-safety: all methods are thread-safe.
#ifndef FEDEC_COMMON_DATA_SAMPLE_CACHE_H_
#define FEDEC_COMMON_DATA_SAMPLE_CACHE_H_

#include <cstddef>
#include <list>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <utility>

#include "common/data/sample.h"

namespace fedec::data {

class SampleCache {
 public:
  explicit SampleCache(size_t budget_bytes) : budget_bytes_(budget_bytes) {}

  // The cached sample for `key` (marking it most recently used), or nullopt.
  std::optional<Sample> Lookup(size_t key);
  // Inserts (or replaces) `key`, evicting least recently used samples to fit.
  void Insert(size_t key, const Sample& sample);

  size_t used_bytes() const;
  size_t budget_bytes() const { return budget_bytes_; }

  static size_t CostBytes(const Sample& sample);

 private:
  struct Entry {
    size_t key;
    Sample sample;
    size_t bytes;
  };
  const size_t budget_bytes_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // Front = most recently used.
  std::unordered_map<size_t, std::list<Entry>::iterator> index_;
  size_t used_bytes_ = 0;
};

}  // namespace fedec::data

#endif  // FEDEC_COMMON_DATA_SAMPLE_CACHE_H_
