// An in-memory data::SampleSource of synthetic samples for the trainer tests: WayFAST
// samples whose traction label is a simple function of the colour (so a model can learn
// it), BADGR samples whose collisions follow from the image brightness.
#ifndef FEDEC_TESTS_COMMON_MODELS_MEMORY_SOURCE_H_
#define FEDEC_TESTS_COMMON_MODELS_MEMORY_SOURCE_H_

#include <vector>

#include "common/data/sample.h"

namespace fedec::models::testing {

class MemorySource : public data::SampleSource {
 public:
  std::vector<data::Sample> samples;
  size_t size() const override { return samples.size(); }
  StatusOr<data::Sample> Get(size_t index) const override {
    if (index >= samples.size()) {
      return Status(StatusCode::kOutOfRange, "no sample " + std::to_string(index));
    }
    return samples[index];
  }
};

// A WayFAST sample of h x w: the left half is dark with mu 50, the right half bright with
// mu 200 when `bright_right`, mirrored otherwise; the path covers the bottom half.
data::Sample WayfastSample(int h, int w, bool bright_right);

// A BADGR sample of h x w with `horizon` steps; a bright image means a collision from
// step 3 on; the episode of a dark image ends (done) at step 6.
data::Sample BadgrSample(int h, int w, int horizon, bool bright);

}  // namespace fedec::models::testing

#endif  // FEDEC_TESTS_COMMON_MODELS_MEMORY_SOURCE_H_
