#include "common/nn/lstm.h"

#include <cmath>

#include "common/base/check.h"
#include "common/nn/flop_counter.h"

namespace fedec::nn {
namespace {
inline float Sig(float x) { return 1.0f / (1.0f + std::exp(-x)); }
}  // namespace

Lstm::Lstm(const std::string& name, int input_size, int hidden_size)
    : input_(input_size), hidden_(hidden_size) {
  CHECK(input_size > 0 && hidden_size > 0);
  weight_ih.name = name + ".weight_ih_l0";
  weight_hh.name = name + ".weight_hh_l0";
  bias_ih.name = name + ".bias_ih_l0";
  bias_hh.name = name + ".bias_hh_l0";
  weight_ih.value.ResizeZero({4 * hidden_size, input_size});
  weight_hh.value.ResizeZero({4 * hidden_size, hidden_size});
  bias_ih.value.ResizeZero({4 * hidden_size});
  bias_hh.value.ResizeZero({4 * hidden_size});
  for (Parameter* p : {&weight_ih, &weight_hh, &bias_ih, &bias_hh}) {
    p->grad.ResizeZero(p->value.shape());
  }
}

void Lstm::Initialize(Rng* rng) {
  const float bound = 1.0f / std::sqrt(static_cast<float>(hidden_));
  for (Parameter* p : {&weight_ih, &weight_hh, &bias_ih, &bias_hh}) {
    FillUniform(rng, bound, &p->value);
  }
}

void Lstm::CollectParameters(std::vector<Parameter*>* out) {
  for (Parameter* p : {&weight_ih, &weight_hh, &bias_ih, &bias_hh}) out->push_back(p);
}

const Tensor& Lstm::Forward(const Tensor& x, const Tensor& h0, const Tensor& c0) {
  CHECK_EQ(x.rank(), 3) << ShapeString(x.shape());
  CHECK_EQ(x.dim(2), input_) << ShapeString(x.shape());
  const int n = x.dim(0), steps = x.dim(1), h = hidden_, g4 = 4 * hidden_;
  CHECK(h0.size() == static_cast<int64_t>(n) * h && c0.size() == h0.size());
  x_ = &x;
  h0_.CopyFrom(h0);
  c0_.CopyFrom(c0);
  gates_.Resize({steps, n, g4});
  cells_.Resize({steps, n, h});
  hs_.Resize({steps, n, h});
  y_.Resize({n, steps, h});
  ConstMapRM wih(weight_ih.value.data(), g4, input_);
  ConstMapRM whh(weight_hh.value.data(), g4, h);
  AddFlops(steps * GemmFlops(n, g4, input_ + h));
  for (int t = 0; t < steps; ++t) {
    MapRM gate(gates_.data() + static_cast<long>(t) * n * g4, n, g4);
    // x_t rows are strided by T*I in x.
    Eigen::Map<const MatrixRM, Eigen::Unaligned, Eigen::OuterStride<>> xt(
        x.data() + static_cast<long>(t) * input_, n, input_,
        Eigen::OuterStride<>(static_cast<long>(steps) * input_));
    const float* h_prev = t == 0 ? h0_.data() : hs_.data() + static_cast<long>(t - 1) * n * h;
    const float* c_prev = t == 0 ? c0_.data() : cells_.data() + static_cast<long>(t - 1) * n * h;
    gate.noalias() = xt * wih.transpose();
    gate.noalias() += ConstMapRM(h_prev, n, h) * whh.transpose();
    for (int i = 0; i < n; ++i) {
      float* gi = gate.data() + static_cast<long>(i) * g4;
      float* ct = cells_.data() + (static_cast<long>(t) * n + i) * h;
      float* ht = hs_.data() + (static_cast<long>(t) * n + i) * h;
      for (int j = 0; j < g4; ++j) gi[j] += bias_ih.value[j] + bias_hh.value[j];
      for (int j = 0; j < h; ++j) {
        const float ig = Sig(gi[j]), fg = Sig(gi[h + j]);
        const float gg = std::tanh(gi[2 * h + j]), og = Sig(gi[3 * h + j]);
        gi[j] = ig;
        gi[h + j] = fg;
        gi[2 * h + j] = gg;
        gi[3 * h + j] = og;
        ct[j] = fg * c_prev[static_cast<long>(i) * h + j] + ig * gg;
        ht[j] = og * std::tanh(ct[j]);
        y_[(static_cast<long>(i) * steps + t) * h + j] = ht[j];
      }
    }
  }
  return y_;
}

const Tensor& Lstm::Backward(const Tensor& dy) {
  CHECK(x_ != nullptr) << "Backward before Forward";
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  const int n = y_.dim(0), steps = y_.dim(1), h = hidden_, g4 = 4 * hidden_;
  ConstMapRM wih(weight_ih.value.data(), g4, input_);
  ConstMapRM whh(weight_hh.value.data(), g4, h);
  MapRM whh_grad(weight_hh.grad.data(), g4, h);
  AddFlops(2 * steps * GemmFlops(n, g4, input_ + h));  // dW and dX, dh.
  dgates_.Resize({n, steps, g4});
  Tensor dh({n, h}), dc({n, h});  // Carried from step t+1.
  for (int t = steps - 1; t >= 0; --t) {
    const float* c_prev = t == 0 ? c0_.data() : cells_.data() + static_cast<long>(t - 1) * n * h;
    for (int i = 0; i < n; ++i) {
      const float* gi = gates_.data() + (static_cast<long>(t) * n + i) * g4;
      const float* ct = cells_.data() + (static_cast<long>(t) * n + i) * h;
      float* dgi = dgates_.data() + (static_cast<long>(i) * steps + t) * g4;
      for (int j = 0; j < h; ++j) {
        const long k = static_cast<long>(i) * h + j;
        const float dht = dh[k] + dy[(static_cast<long>(i) * steps + t) * h + j];
        const float ig = gi[j], fg = gi[h + j], gg = gi[2 * h + j], og = gi[3 * h + j];
        const float tc = std::tanh(ct[j]);
        const float dct = dc[k] + dht * og * (1.0f - tc * tc);
        dgi[j] = dct * gg * ig * (1.0f - ig);
        dgi[h + j] = dct * c_prev[k] * fg * (1.0f - fg);
        dgi[2 * h + j] = dct * ig * (1.0f - gg * gg);
        dgi[3 * h + j] = dht * tc * og * (1.0f - og);
        dc[k] = dct * fg;
      }
    }
    Eigen::Map<const MatrixRM, Eigen::Unaligned, Eigen::OuterStride<>> dg(
        dgates_.data() + static_cast<long>(t) * g4, n, g4,
        Eigen::OuterStride<>(static_cast<long>(steps) * g4));
    const float* h_prev = t == 0 ? h0_.data() : hs_.data() + static_cast<long>(t - 1) * n * h;
    whh_grad.noalias() += dg.transpose() * ConstMapRM(h_prev, n, h);
    MapRM(dh.data(), n, h).noalias() = dg * whh;
  }
  dh0_.CopyFrom(dh);
  dc0_.CopyFrom(dc);
  ConstMapRM dall(dgates_.data(), static_cast<long>(n) * steps, g4);
  ConstMapRM xall(x_->data(), static_cast<long>(n) * steps, input_);
  MapRM(weight_ih.grad.data(), g4, input_).noalias() += dall.transpose() * xall;
  for (int j = 0; j < g4; ++j) {
    const float s = dall.col(j).sum();
    bias_ih.grad[j] += s;
    bias_hh.grad[j] += s;
  }
  dx_.Resize(x_->shape());
  MapRM(dx_.data(), static_cast<long>(n) * steps, input_).noalias() = dall * wih;
  return dx_;
}

}  // namespace fedec::nn
