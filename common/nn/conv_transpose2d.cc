#include "common/nn/conv_transpose2d.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"
#include "common/nn/im2col.h"
#include "common/nn/flop_counter.h"
#include "common/nn/parallel.h"

namespace fedec::nn {
namespace {

void EnsureTransposeThreadBuffers(std::vector<Tensor>* buffers) {
  if (static_cast<int>(buffers->size()) < NumThreads()) {
    buffers->resize(static_cast<size_t>(NumThreads()));
  }
}

}  // namespace

ConvTranspose2d::ConvTranspose2d(const std::string& name, const Conv2dOptions& options)
    : options_(options) {
  CHECK_GT(options.in_channels, 0);
  CHECK_GT(options.out_channels, 0);
  CHECK_GT(options.kernel, 0);
  CHECK_GT(options.stride, 0);
  const int k = options.kernel;
  weight.name = name + ".weight";
  weight.value.ResizeZero({options.in_channels, options.out_channels, k, k});
  weight.grad.ResizeZero(weight.value.shape());
  if (options.bias) {
    bias.name = name + ".bias";
    bias.value.ResizeZero({options.out_channels});
    bias.grad.ResizeZero({options.out_channels});
  }
}

void ConvTranspose2d::Initialize(Rng* rng) {
  const int fan_in = options_.out_channels * options_.kernel * options_.kernel;
  const float bound = 1.0f / std::sqrt(static_cast<float>(fan_in));
  FillUniform(rng, bound, &weight.value);
  if (options_.bias) FillUniform(rng, bound, &bias.value);
}

void ConvTranspose2d::CollectParameters(std::vector<Parameter*>* out) {
  out->push_back(&weight);
  if (options_.bias) out->push_back(&bias);
}

const Tensor& ConvTranspose2d::Forward(const Tensor& x) {
  CHECK_EQ(x.rank(), 4) << ShapeString(x.shape());
  CHECK_EQ(x.dim(1), options_.in_channels) << ShapeString(x.shape());
  x_ = &x;
  const int n = x.dim(0), cin = options_.in_channels, cout = options_.out_channels;
  const int k = options_.kernel, s = options_.stride, p = options_.padding;
  const int ho = (x.dim(2) - 1) * s - 2 * p + k, wo = (x.dim(3) - 1) * s - 2 * p + k;
  CHECK_GT(ho, 0);
  CHECK_GT(wo, 0);
  const ConvGeometry g{cout, ho, wo, k, s, p};  // The output is Im2Col's "image".
  CHECK_EQ(g.out_height(), x.dim(2));
  CHECK_EQ(g.out_width(), x.dim(3));
  const long hw_in = static_cast<long>(x.dim(2)) * x.dim(3);
  const long ckk = static_cast<long>(cout) * k * k;
  const long out_plane = static_cast<long>(cout) * ho * wo;
  y_.Resize({n, cout, ho, wo});
  EnsureTransposeThreadBuffers(&col_);
  ConstMapCM w(weight.value.data(), ckk, cin);
  AddFlops(n * GemmFlops(hw_in, ckk, cin));
  ParallelFor(n, [&](int64_t begin, int64_t end, int t) {
    Tensor& col = col_[static_cast<size_t>(t)];
    col.Resize({static_cast<int>(ckk), static_cast<int>(hw_in)});
    for (int64_t i = begin; i < end; ++i) {
      ConstMapCM xi(x.data() + i * hw_in * cin, hw_in, cin);
      MapCM c(col.data(), hw_in, ckk);
      c.noalias() = xi * w.transpose();
      float* yi = y_.data() + i * out_plane;
      std::fill(yi, yi + out_plane, 0.0f);
      Col2ImAdd(g, col.data(), yi);
      if (options_.bias) {
        for (int o = 0; o < cout; ++o) {
          float* plane = yi + static_cast<long>(o) * ho * wo;
          const float b = bias.value[o];
          for (long j = 0; j < static_cast<long>(ho) * wo; ++j) plane[j] += b;
        }
      }
    }
  });
  return y_;
}

const Tensor& ConvTranspose2d::Backward(const Tensor& dy) {
  CHECK(x_ != nullptr) << "Backward before Forward";
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  const Tensor& x = *x_;
  const int n = x.dim(0), cin = options_.in_channels, cout = options_.out_channels;
  const int k = options_.kernel;
  const int ho = y_.dim(2), wo = y_.dim(3);
  const ConvGeometry g{cout, ho, wo, k, options_.stride, options_.padding};
  const long hw_in = static_cast<long>(x.dim(2)) * x.dim(3);
  const long ckk = static_cast<long>(cout) * k * k;
  const long out_plane = static_cast<long>(cout) * ho * wo;
  dx_.Resize(x.shape());
  EnsureTransposeThreadBuffers(&col_);
  EnsureTransposeThreadBuffers(&dw_);
  EnsureTransposeThreadBuffers(&db_);
  const int threads = static_cast<int>(std::min<int64_t>(NumThreads(), n));
  ConstMapCM w(weight.value.data(), ckk, cin);
  AddFlops(2 * n * GemmFlops(hw_in, ckk, cin));  // dW and dX.
  ParallelFor(n, [&](int64_t begin, int64_t end, int t) {
    Tensor& col = col_[static_cast<size_t>(t)];
    Tensor& dw_t = dw_[static_cast<size_t>(t)];
    Tensor& db_t = db_[static_cast<size_t>(t)];
    col.Resize({static_cast<int>(ckk), static_cast<int>(hw_in)});
    dw_t.ResizeZero({static_cast<int>(ckk), cin});
    db_t.ResizeZero({cout});
    MapCM dw(dw_t.data(), ckk, cin);
    for (int64_t i = begin; i < end; ++i) {
      const float* dyi = dy.data() + i * out_plane;
      Im2Col(g, dyi, col.data());
      ConstMapCM c(col.data(), hw_in, ckk);
      ConstMapCM xi(x.data() + i * hw_in * cin, hw_in, cin);
      dw.noalias() += c.transpose() * xi;
      MapCM dxi(dx_.data() + i * hw_in * cin, hw_in, cin);
      dxi.noalias() = c * w;
      if (options_.bias) {
        for (int o = 0; o < cout; ++o) {
          const float* plane = dyi + static_cast<long>(o) * ho * wo;
          double sum = 0.0;
          for (long j = 0; j < static_cast<long>(ho) * wo; ++j) sum += plane[j];
          db_t[o] += static_cast<float>(sum);
        }
      }
    }
  });
  MapCM wg(weight.grad.data(), ckk, cin);
  for (int t = 0; t < threads; ++t) {
    wg += ConstMapCM(dw_[static_cast<size_t>(t)].data(), ckk, cin);
    if (options_.bias) {
      for (int o = 0; o < cout; ++o) bias.grad[o] += db_[static_cast<size_t>(t)][o];
    }
  }
  return dx_;
}

}  // namespace fedec::nn
