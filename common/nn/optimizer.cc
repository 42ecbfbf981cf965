#include "common/nn/optimizer.h"

#include <cmath>

#include "common/nn/parallel.h"

namespace fedec::nn {
namespace {

std::vector<Parameter*> Trainable(std::vector<Parameter*> params) {
  std::vector<Parameter*> out;
  for (Parameter* p : params) {
    if (p->is_parameter) out.push_back(p);
  }
  return out;
}

// Runs fn(begin, end) over [0, n) on all threads when n is large.
template <typename Fn>
void ForRange(int64_t n, Fn fn) {
  if (n < (1 << 15)) {
    fn(0, n);
  } else {
    ParallelFor(n, [&](int64_t b, int64_t e, int) { fn(b, e); });
  }
}

}  // namespace

void ZeroGrad(const std::vector<Parameter*>& params) {
  for (Parameter* p : params) {
    if (p->is_parameter) p->grad.SetZero();
  }
}

Adam::Adam(std::vector<Parameter*> params, const AdamOptions& options)
    : params_(Trainable(std::move(params))), options_(options) {
  for (Parameter* p : params_) {
    m_.emplace_back(p->value.shape());
    v_.emplace_back(p->value.shape());
  }
}

void Adam::Step() {
  ++steps_;
  const AdamOptions o = options_;
  const double t = static_cast<double>(steps_);
  const float bc1 = static_cast<float>(1.0 - std::pow(static_cast<double>(o.beta1), t));
  const float bc2_sqrt =
      static_cast<float>(std::sqrt(1.0 - std::pow(static_cast<double>(o.beta2), t)));
  const float step_size = o.lr / bc1;
  for (size_t k = 0; k < params_.size(); ++k) {
    float* __restrict p = params_[k]->value.data();
    const float* __restrict g = params_[k]->grad.data();
    float* __restrict m = m_[k].data();
    float* __restrict v = v_[k].data();
    ForRange(params_[k]->value.size(), [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        const float gi = g[i] + o.weight_decay * p[i];
        m[i] = o.beta1 * m[i] + (1.0f - o.beta1) * gi;
        v[i] = o.beta2 * v[i] + (1.0f - o.beta2) * gi * gi;
        const float denom = std::sqrt(v[i]) / bc2_sqrt + o.eps;
        p[i] -= step_size * m[i] / denom;
      }
    });
  }
}

Sgd::Sgd(std::vector<Parameter*> params, const SgdOptions& options)
    : params_(Trainable(std::move(params))), options_(options) {
  for (Parameter* p : params_) buf_.emplace_back(p->value.shape());
}

void Sgd::Step() {
  const SgdOptions o = options_;
  for (size_t k = 0; k < params_.size(); ++k) {
    float* __restrict p = params_[k]->value.data();
    const float* __restrict g = params_[k]->grad.data();
    float* __restrict b = buf_[k].data();
    const bool first = first_;
    ForRange(params_[k]->value.size(), [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        const float gi = g[i] + o.weight_decay * p[i];
        if (o.momentum != 0.0f) {
          b[i] = first ? gi : o.momentum * b[i] + gi;
          p[i] -= o.lr * b[i];
        } else {
          p[i] -= o.lr * gi;
        }
      }
    });
  }
  first_ = false;
}

}  // namespace fedec::nn
