// LabelAgreement: how close the labels `fedec import` estimates from a synthetic robot's
// raw log (tools/sim/raw_log.h) come to the labels the simulator paints for the same
// frames, which know the world's mu and nu exactly.
//
// Rows are paired in order and must show the same colour image (the check that they are
// the same frames). Per frame, the path masks' intersection over union; over all frames
// the pooled IoU (sum of intersections / sum of unions) and the mean per-frame IoU. On
// pixels both masks paint, the error of mu and nu, grouped by the truth's terrain (the
// terrain whose label bytes the truth pixel holds; "obstacle" for the zero-traction
// pixels the simulator paints on and in front of obstacles).
//
// Thread-safety: pure functions.
#ifndef FEDEC_TOOLS_RECORDING_CHECK_LABEL_AGREEMENT_H_
#define FEDEC_TOOLS_RECORDING_CHECK_LABEL_AGREEMENT_H_

#include <map>
#include <string>

#include "common/base/statusor.h"
#include "common/data/sample.h"

namespace fedec::recording_check {

struct TerrainError {
  uint64_t pixels = 0;
  double truth_mu = 0, truth_nu = 0;
  double mu_abs_sum = 0, nu_abs_sum = 0;  // Sums of |imported - truth| over the pixels.
  double mu_signed_sum = 0, nu_signed_sum = 0;
  double mu_mae() const { return pixels ? mu_abs_sum / pixels : 0; }
  double nu_mae() const { return pixels ? nu_abs_sum / pixels : 0; }
  double mu_bias() const { return pixels ? mu_signed_sum / pixels : 0; }
  double nu_bias() const { return pixels ? nu_signed_sum / pixels : 0; }
};

struct LabelAgreement {
  uint64_t frames = 0;
  uint64_t frames_with_path = 0;  // Union not empty.
  uint64_t intersection_pixels = 0, union_pixels = 0;
  uint64_t truth_pixels = 0, imported_pixels = 0;
  double iou_sum = 0;  // Over frames_with_path.
  std::map<std::string, TerrainError> terrains;

  double pooled_iou() const {
    return union_pixels ? static_cast<double>(intersection_pixels) / union_pixels : 0;
  }
  double mean_iou() const { return frames_with_path ? iou_sum / frames_with_path : 0; }
};

// Adds one frame pair. Errors: images of different sizes or colour (not the same frame).
Status AddFrame(const data::Sample& truth, const data::Sample& imported, LabelAgreement& out);

// Every row pair of two sources of equal size; errors name the row.
StatusOr<LabelAgreement> CompareLabels(const data::SampleSource& truth,
                                       const data::SampleSource& imported);

}  // namespace fedec::recording_check

#endif  // FEDEC_TOOLS_RECORDING_CHECK_LABEL_AGREEMENT_H_
