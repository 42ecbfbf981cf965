#include "common/data/sample_cache.h"

namespace fedec::data {

size_t SampleCache::CostBytes(const Sample& s) {
  auto bytes = [](const cv::Mat& m) { return m.total() * m.elemSize(); };
  return bytes(s.color) + bytes(s.depth) + bytes(s.path) + bytes(s.mu) + bytes(s.nu) +
         s.actions.size() * sizeof(s.actions[0]) + s.collision.size() + s.done.size();
}

std::optional<Sample> SampleCache::Lookup(size_t key) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = index_.find(key);
  if (it == index_.end()) return std::nullopt;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->sample;
}

void SampleCache::Insert(size_t key, const Sample& sample) {
  const size_t bytes = CostBytes(sample);
  if (bytes > budget_bytes_) return;
  std::lock_guard<std::mutex> lock(mu_);
  if (auto it = index_.find(key); it != index_.end()) {
    used_bytes_ -= it->second->bytes;
    lru_.erase(it->second);
    index_.erase(it);
  }
  while (used_bytes_ + bytes > budget_bytes_ && !lru_.empty()) {
    used_bytes_ -= lru_.back().bytes;
    index_.erase(lru_.back().key);
    lru_.pop_back();
  }
  lru_.push_front(Entry{key, sample, bytes});
  index_[key] = lru_.begin();
  used_bytes_ += bytes;
}

size_t SampleCache::used_bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return used_bytes_;
}

}  // namespace fedec::data
