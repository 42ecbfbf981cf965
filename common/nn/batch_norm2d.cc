#include "common/nn/batch_norm2d.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/nn/parallel.h"

namespace fedec::nn {

BatchNorm2d::BatchNorm2d(const std::string& name, int channels, bool fused_relu)
    : channels_(channels), fused_relu_(fused_relu) {
  CHECK_GT(channels, 0);
  weight.name = name + ".weight";
  bias.name = name + ".bias";
  running_mean.name = name + ".running_mean";
  running_var.name = name + ".running_var";
  for (Parameter* p : {&weight, &bias, &running_mean, &running_var}) {
    p->value.ResizeZero({channels});
  }
  weight.grad.ResizeZero({channels});
  bias.grad.ResizeZero({channels});
  weight.value.Fill(1.0f);
  running_var.value.Fill(1.0f);
  running_mean.is_parameter = false;
  running_var.is_parameter = false;
  mean_.resize(static_cast<size_t>(channels));
  inv_std_.resize(static_cast<size_t>(channels));
}

void BatchNorm2d::CollectParameters(std::vector<Parameter*>* out) {
  out->push_back(&weight);
  out->push_back(&bias);
  out->push_back(&running_mean);
  out->push_back(&running_var);
}

const Tensor& BatchNorm2d::Forward(const Tensor& x) {
  CHECK_EQ(x.rank(), 4) << ShapeString(x.shape());
  CHECK_EQ(x.dim(1), channels_) << weight.name << " input " << ShapeString(x.shape());
  x_ = &x;
  forward_was_training_ = training_;
  const int n = x.dim(0);
  const long hw = static_cast<long>(x.dim(2)) * x.dim(3);
  const long count = n * hw;
  CHECK(!training_ || count >= 2) << weight.name << ": batch norm needs 2 values per channel";
  y_.Resize(x.shape());
  ParallelFor(channels_, [&](int64_t begin, int64_t end, int) {
    for (int64_t c = begin; c < end; ++c) {
      float mean, inv_std;
      if (training_) {
        // Eigen's reductions are vectorised (a plain float loop is not, without
        // -ffast-math) and sum in a fixed order.
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
          sum += Eigen::Map<const Eigen::VectorXf>(x.data() + (i * channels_ + c) * hw, hw).sum();
        }
        const double m = sum / static_cast<double>(count);
        double sq = 0.0;
        const float mf = static_cast<float>(m);
        for (int i = 0; i < n; ++i) {
          sq += (Eigen::Map<const Eigen::VectorXf>(x.data() + (i * channels_ + c) * hw, hw).array() -
                 mf)
                    .square()
                    .sum();
        }
        const double var = sq / static_cast<double>(count);
        mean = static_cast<float>(m);
        inv_std = static_cast<float>(1.0 / std::sqrt(var + kEps));
        running_mean.value[c] = (1.0f - kMomentum) * running_mean.value[c] + kMomentum * mean;
        const double unbiased = var * static_cast<double>(count) / static_cast<double>(count - 1);
        running_var.value[c] = static_cast<float>((1.0 - kMomentum) * running_var.value[c] +
                                                  kMomentum * unbiased);
      } else {
        mean = running_mean.value[c];
        inv_std = 1.0f / std::sqrt(running_var.value[c] + kEps);
      }
      mean_[static_cast<size_t>(c)] = mean;
      inv_std_[static_cast<size_t>(c)] = inv_std;
      const float scale = weight.value[c] * inv_std;
      const float shift = bias.value[c] - mean * scale;
      for (int i = 0; i < n; ++i) {
        const float* p = x.data() + (i * channels_ + c) * hw;
        float* q = y_.data() + (i * channels_ + c) * hw;
        if (fused_relu_) {
          for (long j = 0; j < hw; ++j) q[j] = std::max(0.0f, p[j] * scale + shift);
        } else {
          for (long j = 0; j < hw; ++j) q[j] = p[j] * scale + shift;
        }
      }
    }
  });
  return y_;
}

const Tensor& BatchNorm2d::Backward(const Tensor& dy) {
  CHECK(x_ != nullptr) << "Backward before Forward";
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  const Tensor& x = *x_;
  const int n = x.dim(0);
  const long hw = static_cast<long>(x.dim(2)) * x.dim(3);
  const double count = static_cast<double>(n * hw);
  dx_.Resize(x.shape());
  ParallelFor(channels_, [&](int64_t begin, int64_t end, int) {
    for (int64_t c = begin; c < end; ++c) {
      const float mean = mean_[static_cast<size_t>(c)];
      const float inv_std = inv_std_[static_cast<size_t>(c)];
      // With the fused ReLU, the gradient through it is dy where y > 0; it is written
      // into dx first, then reduced with Eigen's vectorised sums.
      double sum_dy = 0.0, sum_dy_xhat = 0.0;
      for (int i = 0; i < n; ++i) {
        const long off = (i * channels_ + c) * hw;
        const float *g = dy.data() + off, *q = y_.data() + off;
        float* r = dx_.data() + off;
        if (fused_relu_) {
          for (long j = 0; j < hw; ++j) r[j] = q[j] > 0.0f ? g[j] : 0.0f;
        } else {
          std::copy(g, g + hw, r);
        }
        Eigen::Map<const Eigen::ArrayXf> d(r, hw), xv(x.data() + off, hw);
        sum_dy += d.sum();
        sum_dy_xhat += (d * (xv - mean)).sum();
      }
      sum_dy_xhat *= inv_std;
      weight.grad[c] += static_cast<float>(sum_dy_xhat);
      bias.grad[c] += static_cast<float>(sum_dy);
      const float gamma = weight.value[c];
      const float k = gamma * inv_std;
      // Train: dx = k * (dy - mean(dy) - xhat * mean(dy * xhat)); eval: dx = k * dy.
      const float mean_dy = forward_was_training_ ? static_cast<float>(sum_dy / count) : 0.0f;
      const float mean_dyx =
          forward_was_training_ ? static_cast<float>(sum_dy_xhat / count) : 0.0f;
      const float a = k * mean_dyx * inv_std;
      const float b = k * (mean * mean_dyx * inv_std - mean_dy);
      for (int i = 0; i < n; ++i) {
        const long off = (i * channels_ + c) * hw;
        const float* p = x.data() + off;
        float* r = dx_.data() + off;
        // k * (d - mean_dy - (p - mean) * inv_std * mean_dyx), with d already in r.
        for (long j = 0; j < hw; ++j) r[j] = k * r[j] - a * p[j] + b;
      }
    }
  });
  return dx_;
}

}  // namespace fedec::nn
