#include "common/nn/linear.h"

#include <cmath>

#include "common/base/check.h"
#include "common/nn/flop_counter.h"
#include "common/nn/parallel.h"

namespace fedec::nn {
namespace {
// Below this many multiply-adds a GEMM runs on the calling thread.
constexpr int64_t kParallelMacs = 1 << 18;
}  // namespace

Linear::Linear(const std::string& name, int in_features, int out_features, bool bias)
    : in_(in_features), out_(out_features), has_bias_(bias) {
  CHECK(in_features > 0 && out_features > 0);
  weight.name = name + ".weight";
  weight.value.ResizeZero({out_features, in_features});
  weight.grad.ResizeZero({out_features, in_features});
  if (bias) {
    this->bias.name = name + ".bias";
    this->bias.value.ResizeZero({out_features});
    this->bias.grad.ResizeZero({out_features});
  }
}

void Linear::Initialize(Rng* rng) {
  const float bound = 1.0f / std::sqrt(static_cast<float>(in_));
  FillUniform(rng, bound, &weight.value);
  if (has_bias_) FillUniform(rng, bound, &bias.value);
}

void Linear::CollectParameters(std::vector<Parameter*>* out) {
  out->push_back(&weight);
  if (has_bias_) out->push_back(&bias);
}

const Tensor& Linear::Forward(const Tensor& x) {
  CHECK_GE(x.rank(), 1);
  const int n = x.dim(0);
  CHECK_EQ(x.size(), static_cast<int64_t>(n) * in_)
      << weight.name << " input " << ShapeString(x.shape());
  x_ = &x;
  y_.Resize({n, out_});
  ConstMapRM xm(x.data(), n, in_);
  ConstMapRM w(weight.value.data(), out_, in_);
  AddFlops(GemmFlops(n, out_, in_));
  auto run = [&](int64_t begin, int64_t end, int) {
    const int cols = static_cast<int>(end - begin);
    MapRM y(y_.data(), n, out_);
    y.middleCols(begin, cols).noalias() = xm * w.middleRows(begin, cols).transpose();
    if (has_bias_) {
      for (int i = 0; i < n; ++i) {
        for (int64_t o = begin; o < end; ++o) y(i, o) += bias.value[o];
      }
    }
  };
  if (static_cast<int64_t>(n) * in_ * out_ < kParallelMacs) {
    run(0, out_, 0);
  } else {
    ParallelFor(out_, run);
  }
  return y_;
}

const Tensor& Linear::Backward(const Tensor& dy) {
  CHECK(x_ != nullptr) << "Backward before Forward";
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  const int n = dy.dim(0);
  ConstMapRM xm(x_->data(), n, in_);
  ConstMapRM d(dy.data(), n, out_);
  ConstMapRM w(weight.value.data(), out_, in_);
  const bool parallel = static_cast<int64_t>(n) * in_ * out_ >= kParallelMacs;
  AddFlops(GemmFlops(n, out_, in_) * (needs_input_grad_ ? 2 : 1));  // dW (and dX).
  auto weight_grad = [&](int64_t begin, int64_t end, int) {
    const int rows = static_cast<int>(end - begin);
    MapRM wg(weight.grad.data(), out_, in_);
    wg.middleRows(begin, rows).noalias() += d.middleCols(begin, rows).transpose() * xm;
    if (has_bias_) {
      for (int64_t o = begin; o < end; ++o) bias.grad[o] += d.col(o).sum();
    }
  };
  if (parallel) {
    ParallelFor(out_, weight_grad);
  } else {
    weight_grad(0, out_, 0);
  }
  if (!needs_input_grad_) return dx_;
  dx_.Resize(x_->shape());
  auto input_grad = [&](int64_t begin, int64_t end, int) {
    const int cols = static_cast<int>(end - begin);
    MapRM dx(dx_.data(), n, in_);
    dx.middleCols(begin, cols).noalias() = d * w.middleCols(begin, cols);
  };
  if (parallel) {
    ParallelFor(in_, input_grad);
  } else {
    input_grad(0, in_, 0);
  }
  return dx_;
}

}  // namespace fedec::nn
