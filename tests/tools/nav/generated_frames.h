// An in-memory data::SampleSource of the first n samples a sim::RobotDataGenerator
// makes for one environment and seed: real rendered frames with their labels, for the
// nav tests that train or federate a model on a few of them.
//
// Thread-safety: const after construction.
#ifndef FEDEC_TESTS_TOOLS_NAV_GENERATED_FRAMES_H_
#define FEDEC_TESTS_TOOLS_NAV_GENERATED_FRAMES_H_

#include <cstdint>
#include <vector>

#include "common/data/sample.h"
#include "tools/sim/robot_data.h"

namespace fedec::nav::testing {

class GeneratedFrames final : public data::SampleSource {
 public:
  GeneratedFrames(sim::Environment environment, uint64_t seed, int n) {
    sim::RobotDataOptions o;
    o.environment = environment;
    o.seed = seed;
    sim::RobotDataGenerator generator(o);
    for (int i = 0; i < n; ++i) samples_.push_back(generator.Next().sample);
  }
  size_t size() const override { return samples_.size(); }
  StatusOr<data::Sample> Get(size_t i) const override { return samples_.at(i); }

 private:
  std::vector<data::Sample> samples_;
};

}  // namespace fedec::nav::testing

#endif  // FEDEC_TESTS_TOOLS_NAV_GENERATED_FRAMES_H_
