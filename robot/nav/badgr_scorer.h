// BadgrScorer: a trained BADGR model as the sampling planner's collision scorer. BADGR
// predicts, from one image and H actions (v, omega) of `action_step_s` each (0.25 s, the
// fleet's planning step), a collision logit per step; the label of step t is "collided at
// or before step t", so the scorer reports, per step, the largest sigmoid up to that step
// (the network does not force its outputs to be monotone).
//
// Candidates are the planner's sequences of dt controls; each is resampled to H BADGR
// actions by averaging the controls over each action's interval (time-weighted), holding
// the last control if the sequence is shorter than H x action_step_s (with the planner's
// default 8 x 0.25 s that is the identity). The frame is preprocessed once by the
// trainer's own models::BatchBuilder (RGB to [-1, 1] at the preset's size) and shared by
// every candidate (models::Badgr's one-image forward); actions are normalised and
// clamped as in training (v in [0.75, 1.25] m/s maps to [-1, 1], slower is -1).
//
// Thread-safety: not thread-safe; one per control loop.
#ifndef FEDEC_ROBOT_NAV_BADGR_SCORER_H_
#define FEDEC_ROBOT_NAV_BADGR_SCORER_H_

#include <array>
#include <span>
#include <vector>

#include "common/base/status.h"
#include "common/models/batch_builder.h"
#include "common/sim/renderer.h"
#include "robot/nav/control_sequence.h"
#include "robot/nav/nav_model.h"

namespace fedec::robot::nav {

// The H actions a sequence of dt_s controls amounts to. REQUIRES: !controls.empty(),
// dt_s > 0, action_step_s > 0, horizon >= 1.
std::vector<std::array<float, 2>> ResampleActions(const ControlSequence& controls, double dt_s,
                                                  double action_step_s, int horizon);

class BadgrScorer {
 public:
  // REQUIRES: model.preset.kind == kBadgr and model.model is set; `model` outlives this.
  BadgrScorer(NavModel* model, double dt_s, double action_step_s = 0.25);

  int horizon() const;

  // p_collision[i * H + t] in [0, 1] for step t of candidates[i] seen in `frame`.
  // REQUIRES: p_collision.size() == candidates.size() * H. Errors: a frame without colour.
  Status Score(const sim::Frame& frame, std::span<const ControlSequence> candidates,
               std::span<double> p_collision);

 private:
  NavModel* model_;
  double dt_s_, action_step_s_;
  models::BatchBuilder builder_;
  models::Batch batch_;
  std::vector<data::Sample> frame_;  // One sample: the frame.
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_BADGR_SCORER_H_
