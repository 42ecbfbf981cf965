#include "robot/nav/badgr_scorer.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace fedec::robot::nav {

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
      const Control& u = controls[static_cast<size_t>(
          std::min<int>(k, static_cast<int>(controls.size()) - 1))];
      v += overlap * u.v_m_per_s;
      omega += overlap * u.omega_rad_per_s;
    }
    actions.push_back({static_cast<float>(v / action_step_s),
                       static_cast<float>(omega / action_step_s)});
  }
  return actions;
}

BadgrScorer::BadgrScorer(NavModel* model, double dt_s, double action_step_s)
    : model_(model), dt_s_(dt_s), action_step_s_(action_step_s), builder_(model->preset) {
  CHECK(model_->model != nullptr);
  CHECK(model_->preset.kind == models::ModelKind::kBadgr) << model_->preset.name;
}

int BadgrScorer::horizon() const { return model_->preset.horizon; }

Status BadgrScorer::Score(const sim::Frame& frame, std::span<const ControlSequence> candidates,
                          std::span<double> p_collision) {
  const int horizon = model_->preset.horizon;
  const size_t h = static_cast<size_t>(horizon);
  CHECK_EQ(candidates.size() * h, p_collision.size());
  if (candidates.empty()) return OkStatus();
  if (frame.color.empty()) return InvalidArgumentError("scoring candidates: the frame has no colour");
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
  for (size_t i = 0; i < candidates.size(); ++i) {
    const auto actions = ResampleActions(candidates[i], dt_s_, action_step_s_, horizon);
    for (size_t t = 0; t < h; ++t) {
      const std::array<float, 2> a = models::NormalizedBadgrAction(actions[t]);
      batch_.actions[static_cast<int64_t>(2 * (i * h + t))] = a[0];
      batch_.actions[static_cast<int64_t>(2 * (i * h + t) + 1)] = a[1];
    }
  }
  const models::Tensor& logits = model_->model->Forward(batch_);
  CHECK_EQ(logits.size(), static_cast<int64_t>(n) * horizon);
  for (size_t i = 0; i < candidates.size(); ++i) {
    float top = -INFINITY;
    for (size_t t = 0; t < h; ++t) {
      top = std::max(top, logits[static_cast<int64_t>(i * h + t)]);
      p_collision[i * h + t] = 1.0 / (1.0 + std::exp(-static_cast<double>(top)));
    }
  }
  return OkStatus();
}

}  // namespace fedec::robot::nav
