// ValidationMix: the dataset a federation trains on when its robots learn from imported
// labels, but is scored on the truth: the rows of the validation split (the split
// fedec-robot and the experiment use, by the colour image's path) carry the truth's
// labels, every other row the imported ones. Trained on it, a federation's validation
// loss is measured against the same truth labels as a federation trained on the truth
// itself, so the two compare.
//
// Thread-safety: a function.
#ifndef FEDEC_TOOLS_RECORDING_CHECK_VALIDATION_MIX_H_
#define FEDEC_TOOLS_RECORDING_CHECK_VALIDATION_MIX_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/data/dataset.h"

namespace fedec::recording_check {

struct MixReport {
  size_t train_rows = 0, validation_rows = 0;
  std::vector<size_t> validation_indices;  // The rows carrying the truth's labels, ascending.
};

// Writes the mixed dataset to `out_dir`. REQUIRES: the two folders hold the same frames
// in the same order with the same colour paths (a raw log's truth and its import).
// Errors: sizes or colour paths that differ, the files.
StatusOr<MixReport> WriteValidationMix(const data::Dataset& truth, const data::Dataset& imported,
                                       double validation_fraction, uint64_t seed,
                                       const std::string& out_dir);

}  // namespace fedec::recording_check

#endif  // FEDEC_TOOLS_RECORDING_CHECK_VALIDATION_MIX_H_
