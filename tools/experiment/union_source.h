// UnionSource: several SampleSources seen as one, back to back (index i of the union is
// index i - offset_k of part k). Central learning trains on the union of every robot's
// training split.
//
// Thread-safety: as thread-safe as its parts (Get only reads).
#ifndef FEDEC_TOOLS_EXPERIMENT_UNION_SOURCE_H_
#define FEDEC_TOOLS_EXPERIMENT_UNION_SOURCE_H_

#include <cstddef>
#include <vector>

#include "common/data/sample.h"

namespace fedec::experiment {

class UnionSource final : public data::SampleSource {
 public:
  // The parts must outlive the union.
  explicit UnionSource(std::vector<const data::SampleSource*> parts);
  size_t size() const override { return offsets_.back(); }
  StatusOr<data::Sample> Get(size_t index) const override;

 private:
  std::vector<const data::SampleSource*> parts_;
  std::vector<size_t> offsets_;  // offsets_[k] = rows before part k; back() = size().
};

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_UNION_SOURCE_H_
