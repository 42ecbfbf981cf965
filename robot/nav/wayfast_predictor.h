// WayfastPredictor: a trained WayFAST model as the closed loop's TraversabilityPredictor.
// A rendered frame (8-bit BGR colour, 16-bit depth in millimetres, as a dataset sample
// stores them) goes through the trainer's own preprocessing (models::BatchBuilder without
// augmentation: ImageNet-normalised RGB, normalised depth, resized to the preset's input
// with bilinear colour and nearest depth when the frame is of another size), one forward
// pass in evaluation mode (running batch-norm statistics), and the [1, 1, H, W] sigmoid
// output, resized back to the frame's size when they differ (bilinear), is the per-pixel
// mu_hat in (0, 1), row-major, the frame's size. Pixels without depth get a prediction
// too; the ground projection skips them.
//
// The frame should be rendered at the resolution the fleet was trained at (the fleet's
// data size, `fedec synth --height/--width`), since that is what the model has seen.
//
// Thread-safety: not thread-safe (the model caches activations); one per control loop.
#ifndef FEDEC_ROBOT_NAV_WAYFAST_PREDICTOR_H_
#define FEDEC_ROBOT_NAV_WAYFAST_PREDICTOR_H_

#include <vector>

#include "common/base/statusor.h"
#include "common/models/batch_builder.h"
#include "robot/nav/camera_frame.h"
#include "robot/nav/nav_model.h"

namespace fedec::robot::nav {

class WayfastPredictor {
 public:
  // REQUIRES: model.preset.kind == kWayfast and model.model is set; `model` outlives this.
  explicit WayfastPredictor(NavModel* model);

  // Errors: a frame without colour or depth, or of the wrong pixel types.
  StatusOr<std::vector<float>> Predict(const CameraFrame& frame);

 private:
  NavModel* model_;
  models::BatchBuilder builder_;
  models::Batch batch_;
  std::vector<data::Sample> samples_;
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_WAYFAST_PREDICTOR_H_
