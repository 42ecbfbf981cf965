#include "robot/nav/badgr_scorer.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::robot::nav {
namespace {

// The speeds NormalizedBadgrAction maps onto [-1, 1] (batch_builder.h), the fleet's range.
constexpr double kTrainedMinSpeedMPerS = 0.75;
constexpr double kTrainedMaxSpeedMPerS = 1.25;

}  // namespace

std::vector<std::array<float, 2>> ResampleActions(const ControlSequence& controls, double dt_s,
                                                  double action_step_s, int horizon) {
  CHECK(!controls.empty());
  CHECK(dt_s > 0 && action_step_s > 0 && horizon >= 1);
  std::vector<std::array<float, 2>> actions;
  actions.reserve(static_cast<size_t>(horizon));
  for (int t = 0; t < horizon; ++t) {
    const double begin = t * action_step_s, end = begin + action_step_s;
    double v = 0, omega = 0;
    // Control k covers [k dt, (k + 1) dt); past the end the last one is held.
    const int first = static_cast<int>(std::floor(begin / dt_s + 1e-9));
    for (int k = first; k * dt_s < end - 1e-9; ++k) {
      const double overlap = std::min(end, (k + 1) * dt_s) - std::max(begin, k * dt_s);
      const Control& u =
          controls[static_cast<size_t>(std::min<int>(k, static_cast<int>(controls.size()) - 1))];
      v += overlap * u.v_m_per_s;
      omega += overlap * u.omega_rad_per_s;
    }
    actions.push_back(
        {static_cast<float>(v / action_step_s), static_cast<float>(omega / action_step_s)});
  }
  return actions;
}

std::vector<double> DistanceMatchedP(std::span<const std::array<float, 2>> actions,
                                     std::span<const double> p_step, double step_s,
                                     double v_min_m_per_s, double v_max_m_per_s) {
  CHECK_EQ(actions.size(), p_step.size());
  CHECK(step_s > 0 && v_min_m_per_s > 0 && v_min_m_per_s <= v_max_m_per_s);
  std::vector<double> assumed_m(actions.size());  // D_t.
  double sum = 0;
  for (size_t t = 0; t < actions.size(); ++t) {
    sum += std::clamp(static_cast<double>(actions[t][0]), v_min_m_per_s, v_max_m_per_s) * step_s;
    assumed_m[t] = sum;
  }
  std::vector<double> out(actions.size());
  double driven_m = 0;
  size_t k = 0;  // The first step whose D_k >= driven_m; d_t <= D_t, so k <= t.
  for (size_t t = 0; t < actions.size(); ++t) {
    driven_m += std::max(0.0, static_cast<double>(actions[t][0])) * step_s;
    while (k < t && assumed_m[k] < driven_m) ++k;
    const double d0 = k == 0 ? 0 : assumed_m[k - 1], p0 = k == 0 ? 0 : p_step[k - 1];
    const double f =
        assumed_m[k] > d0 ? std::clamp((driven_m - d0) / (assumed_m[k] - d0), 0.0, 1.0) : 1.0;
    out[t] = p0 + f * (p_step[k] - p0);
  }
  return out;
}

BadgrScorer::BadgrScorer(NavModel* model, double dt_s, const BadgrScorerOptions& options)
    : model_(model), dt_s_(dt_s), options_(options), logit_shift_(0), builder_(model->preset) {
  const double pi = options.training_positive_rate;
  CHECK(pi >= 0 && pi < 1) << pi;
  if (pi > 0) logit_shift_ = static_cast<float>(std::log(pi / (1 - pi)));
  CHECK(model_->model != nullptr);
  CHECK(model_->preset.kind == models::ModelKind::kBadgr) << model_->preset.name;
}

int BadgrScorer::horizon() const { return model_->preset.horizon; }

Status BadgrScorer::Score(const CameraFrame& frame, std::span<const ControlSequence> candidates,
                          std::span<double> p_collision) {
  const int horizon = model_->preset.horizon;
  const size_t h = static_cast<size_t>(horizon);
  CHECK_EQ(candidates.size() * h, p_collision.size());
  if (candidates.empty()) return OkStatus();
  if (frame.color.empty())
    return InvalidArgumentError("scoring candidates: the frame has no colour");
  frame_.resize(1);
  data::Sample& s = frame_[0];
  s.color = frame.color;
  s.actions.assign(h, {1.0f, 0.0f});  // Replaced below; the builder checks the lengths.
  s.collision.assign(h, 0);
  s.done.assign(h, 0);
  Status built = builder_.Build(frame_, /*rng=*/nullptr, &batch_);
  if (!built.ok()) return built.WithContext("scoring candidates");
  const int n = static_cast<int>(candidates.size());
  batch_.actions.Resize({n, horizon, 2});
  std::vector<std::vector<std::array<float, 2>>> actions(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    actions[i] = ResampleActions(candidates[i], dt_s_, options_.action_step_s, horizon);
    for (size_t t = 0; t < h; ++t) {
      const std::array<float, 2> a = models::NormalizedBadgrAction(actions[i][t]);
      batch_.actions[static_cast<int64_t>(2 * (i * h + t))] = a[0];
      batch_.actions[static_cast<int64_t>(2 * (i * h + t) + 1)] = a[1];
    }
  }
  const models::Tensor& logits = model_->model->Forward(batch_);
  CHECK_EQ(logits.size(), static_cast<int64_t>(n) * horizon);
  for (size_t i = 0; i < candidates.size(); ++i) {
    float top = -INFINITY;
    std::span<double> p = p_collision.subspan(i * h, h);
    for (size_t t = 0; t < h; ++t) {
      top = std::max(top, logits[static_cast<int64_t>(i * h + t)] + logit_shift_);
      p[t] = 1.0 / (1.0 + std::exp(-static_cast<double>(top)));
    }
    if (options_.match_distance) {
      const std::vector<double> matched = DistanceMatchedP(
          actions[i], p, options_.action_step_s, kTrainedMinSpeedMPerS, kTrainedMaxSpeedMPerS);
      std::copy(matched.begin(), matched.end(), p.begin());
    }
  }
  return OkStatus();
}

}  // namespace fedec::robot::nav
