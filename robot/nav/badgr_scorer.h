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
// Slower than trained (ours): the fleet drove at 0.75-1.25 m/s (sim/episode.h), so a
// slower action reaches the model clamped to 0.75 m/s and a candidate that stands still
// is scored as one that drives 1.5 m in 2 s: the model cannot tell that stopping is safe,
// and when it sees an obstacle close ahead every candidate, stopping included, gets the
// same high p (seen in Table III's parking lot before collisions: docs/navigation.md,
// "BADGR models that drive", cause 1). With `match_distance` (the default) the p of a step is read
// off the model's cumulative curve at the distance the candidate has actually driven, not
// at the time: obstacles are static, so driving the clamped sequence's path more slowly
// meets them later. This is exact for standing still (p = 0: the round body cannot hit
// anything by turning on the spot) and for the trained speeds (unchanged), an
// approximation in between (a slower arc of the same omega is tighter).
//
// Prior correction (ours): the models are trained with class-balanced batches
// (batch_builder.h: colliding and free steps carry half the weight each), which is
// training under a 50 % prior of collision; their p is the posterior under that prior,
// about 0.17-0.26 on free candidates in Table III's loop, so that 50 p (the planner's
// collision cost) outweighed metres of progress and standing still won. With
// `training_positive_rate` = pi (the share of colliding kept steps in the fleet's data,
// 9-11 %) each logit is shifted by log(pi / (1 - pi)), Bayes' rule for the change of
// prior, giving the posterior under the data's own rate. 0.5 (or 0) leaves the logits as
// they are. The shift is monotone: it changes no ranking, only the trade against the goal
// and what the memory's threshold means.
//
// Thread-safety: not thread-safe; one per control loop.
#ifndef FEDEC_ROBOT_NAV_BADGR_SCORER_H_
#define FEDEC_ROBOT_NAV_BADGR_SCORER_H_

#include <array>
#include <span>
#include <vector>

#include "common/base/status.h"
#include "common/models/batch_builder.h"
#include "robot/nav/camera_frame.h"
#include "robot/nav/control_sequence.h"
#include "robot/nav/nav_model.h"

namespace fedec::robot::nav {

// The H actions a sequence of dt_s controls amounts to. REQUIRES: !controls.empty(),
// dt_s > 0, action_step_s > 0, horizon >= 1.
std::vector<std::array<float, 2>> ResampleActions(const ControlSequence& controls, double dt_s,
                                                  double action_step_s, int horizon);

// p_step[t] read at the distance driven: with d_t = sum_{s <= t} max(v_s, 0) step and D_t
// = sum_{s <= t} clamp(v_s, v_min, v_max) step the distance the model assumed, out[t] is
// the linear interpolation of (0, 0), (D_0, p_0), ..., (D_{H-1}, p_{H-1}) at d_t.
// REQUIRES: actions.size() == p_step.size(), step_s > 0, 0 < v_min <= v_max.
std::vector<double> DistanceMatchedP(std::span<const std::array<float, 2>> actions,
                                     std::span<const double> p_step, double step_s,
                                     double v_min_m_per_s, double v_max_m_per_s);

struct BadgrScorerOptions {
  double action_step_s = 0.25;  // The fleet's planning step.
  bool match_distance = true;
  double training_positive_rate = 0.1;  // In (0, 1); 0.5 or 0: no prior correction.
};

class BadgrScorer {
 public:
  // REQUIRES: model.preset.kind == kBadgr and model.model is set; `model` outlives this.
  BadgrScorer(NavModel* model, double dt_s, const BadgrScorerOptions& options = {});

  int horizon() const;

  // p_collision[i * H + t] in [0, 1] for step t of candidates[i] seen in `frame`.
  // REQUIRES: p_collision.size() == candidates.size() * H. Errors: a frame without colour.
  Status Score(const CameraFrame& frame, std::span<const ControlSequence> candidates,
               std::span<double> p_collision);

 private:
  NavModel* model_;
  double dt_s_;
  BadgrScorerOptions options_;
  float logit_shift_;
  models::BatchBuilder builder_;
  models::Batch batch_;
  std::vector<data::Sample> frame_;  // One sample: the frame.
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_BADGR_SCORER_H_
