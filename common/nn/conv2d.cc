#include "common/nn/conv2d.h"

#include <cmath>

#include "common/base/check.h"
#include "common/nn/im2col.h"
#include "common/nn/flop_counter.h"
#include "common/nn/parallel.h"

namespace fedec::nn {
namespace {

void EnsureThreadBuffers(std::vector<Tensor>* buffers) {
  if (static_cast<int>(buffers->size()) < NumThreads()) {
    buffers->resize(static_cast<size_t>(NumThreads()));
  }
}

// Output rows per block: the block's column matrix holds about kBlockFloats values
// (~512 KB), so it stays in the core's L2 cache between Im2Col and the GEMM.
constexpr long kBlockFloats = 1 << 17;

int RowsPerBlock(long ckk, int wo, int ho) {
  const long rows = std::max<long>(1, kBlockFloats / std::max<long>(1, ckk * wo));
  return static_cast<int>(std::min<long>(rows, ho));
}

using StridedMapCM = Eigen::Map<MatrixCM, Eigen::Unaligned, Eigen::OuterStride<>>;
using ConstStridedMapCM = Eigen::Map<const MatrixCM, Eigen::Unaligned, Eigen::OuterStride<>>;

// The im2col path of one batch item's backward pass, `block_rows` output rows at a time:
// dw += col' dy for each block and, when dxi is set, dxi += col2im(dy w') (zeroed first).
void BackwardItemInBlocks(const ConvGeometry& g, const float* xi, const float* dyi, int cout,
                          int block_rows, const ConstMapCM& w, Tensor& col, Tensor& dcol,
                          MapCM& dw, float* dxi) {
  const int ho = g.out_height(), wo = g.out_width();
  const long hw = static_cast<long>(ho) * wo;
  const long ckk = static_cast<long>(g.channels) * g.kernel * g.kernel;
  if (dxi != nullptr) {
    std::fill(dxi, dxi + static_cast<long>(g.channels) * g.height * g.width, 0.0f);
  }
  for (int r0 = 0; r0 < ho; r0 += block_rows) {
    const int r1 = std::min(ho, r0 + block_rows);
    const long m = static_cast<long>(r1 - r0) * wo;
    ConstStridedMapCM d(dyi + static_cast<long>(r0) * wo, m, cout, Eigen::OuterStride<>(hw));
    Im2ColRows(g, xi, r0, r1, col.data());
    dw.noalias() += ConstMapCM(col.data(), m, ckk).transpose() * d;
    if (dxi == nullptr) continue;
    MapCM(dcol.data(), m, ckk).noalias() = d * w.transpose();
    Col2ImAddRows(g, dcol.data(), r0, r1, dxi);
  }
}

}  // namespace

Conv2d::Conv2d(const std::string& name, const Conv2dOptions& options) : options_(options) {
  CHECK_GT(options.in_channels, 0);
  CHECK_GT(options.out_channels, 0);
  CHECK_GT(options.kernel, 0);
  CHECK_GT(options.stride, 0);
  CHECK_GE(options.padding, 0);
  const int k = options.kernel;
  weight.name = name + ".weight";
  weight.value.ResizeZero({options.out_channels, options.in_channels, k, k});
  weight.grad.ResizeZero(weight.value.shape());
  if (options.bias) {
    bias.name = name + ".bias";
    bias.value.ResizeZero({options.out_channels});
    bias.grad.ResizeZero({options.out_channels});
  }
}

void Conv2d::Initialize(Rng* rng) {
  const int fan_in = options_.in_channels * options_.kernel * options_.kernel;
  const float bound = 1.0f / std::sqrt(static_cast<float>(fan_in));
  FillUniform(rng, bound, &weight.value);
  if (options_.bias) FillUniform(rng, bound, &bias.value);
}

void Conv2d::CollectParameters(std::vector<Parameter*>* out) {
  out->push_back(&weight);
  if (options_.bias) out->push_back(&bias);
}

bool Conv2d::Direct() const {
  return options_.kernel == 1 && options_.stride == 1 && options_.padding == 0;
}

const Tensor& Conv2d::Forward(const Tensor& x) {
  CHECK_EQ(x.rank(), 4) << ShapeString(x.shape());
  CHECK_EQ(x.dim(1), options_.in_channels) << ShapeString(x.shape());
  const ConvGeometry g{options_.in_channels, x.dim(2), x.dim(3),
                       options_.kernel,      options_.stride, options_.padding};
  const int ho = g.out_height(), wo = g.out_width();
  CHECK_GT(ho, 0) << "conv " << weight.name << " input " << ShapeString(x.shape());
  CHECK_GT(wo, 0) << "conv " << weight.name << " input " << ShapeString(x.shape());
  x_ = &x;
  const int n = x.dim(0), cout = options_.out_channels;
  const long hw = static_cast<long>(ho) * wo;
  const long ckk = static_cast<long>(g.channels) * g.kernel * g.kernel;
  const long in_plane = static_cast<long>(g.channels) * g.height * g.width;
  y_.Resize({n, cout, ho, wo});
  EnsureThreadBuffers(&col_);
  const bool direct = Direct();
  ConstMapCM w(weight.value.data(), ckk, cout);
  const int block_rows = RowsPerBlock(ckk, wo, ho);
  AddFlops(n * GemmFlops(hw, cout, ckk));
  ParallelFor(n, [&](int64_t begin, int64_t end, int t) {
    Tensor& col = col_[static_cast<size_t>(t)];
    if (!direct) col.Resize({static_cast<int>(ckk), block_rows * wo});
    for (int64_t i = begin; i < end; ++i) {
      const float* xi = x.data() + i * in_plane;
      float* yi = y_.data() + i * hw * cout;
      if (direct) {
        MapCM(yi, hw, cout).noalias() = ConstMapCM(xi, hw, ckk) * w;
      } else {
        for (int r0 = 0; r0 < ho; r0 += block_rows) {
          const int r1 = std::min(ho, r0 + block_rows);
          const long m = static_cast<long>(r1 - r0) * wo;
          Im2ColRows(g, xi, r0, r1, col.data());
          StridedMapCM y(yi + static_cast<long>(r0) * wo, m, cout, Eigen::OuterStride<>(hw));
          y.noalias() = ConstMapCM(col.data(), m, ckk) * w;
        }
      }
      if (options_.bias) {
        MapCM y(yi, hw, cout);
        for (int o = 0; o < cout; ++o) y.col(o).array() += bias.value[o];
      }
    }
  });
  return y_;
}

const Tensor& Conv2d::Backward(const Tensor& dy) {
  CHECK(x_ != nullptr) << "Backward before Forward";
  CHECK(dy.shape() == y_.shape()) << ShapeString(dy.shape()) << " vs " << ShapeString(y_.shape());
  const Tensor& x = *x_;
  const ConvGeometry g{options_.in_channels, x.dim(2), x.dim(3),
                       options_.kernel,      options_.stride, options_.padding};
  const int n = x.dim(0), cout = options_.out_channels;
  const long hw = static_cast<long>(g.out_height()) * g.out_width();
  const long ckk = static_cast<long>(g.channels) * g.kernel * g.kernel;
  const long in_plane = static_cast<long>(g.channels) * g.height * g.width;
  const bool direct = Direct();
  if (needs_input_grad_) dx_.Resize(x.shape());
  EnsureThreadBuffers(&col_);
  EnsureThreadBuffers(&dcol_);
  EnsureThreadBuffers(&dw_);
  EnsureThreadBuffers(&db_);
  const int threads = static_cast<int>(std::min<int64_t>(NumThreads(), n));
  ConstMapCM w(weight.value.data(), ckk, cout);
  const int ho = g.out_height(), wo = g.out_width();
  const int block_rows = RowsPerBlock(ckk, wo, ho);
  AddFlops(n * GemmFlops(hw, cout, ckk) * (needs_input_grad_ ? 2 : 1));  // dW (and dX).
  ParallelFor(n, [&](int64_t begin, int64_t end, int t) {
    Tensor& col = col_[static_cast<size_t>(t)];
    Tensor& dcol = dcol_[static_cast<size_t>(t)];
    Tensor& dw_t = dw_[static_cast<size_t>(t)];
    Tensor& db_t = db_[static_cast<size_t>(t)];
    dw_t.ResizeZero({static_cast<int>(ckk), cout});
    db_t.ResizeZero({cout});
    MapCM dw(dw_t.data(), ckk, cout);
    if (!direct) col.Resize({static_cast<int>(ckk), block_rows * wo});
    if (!direct && needs_input_grad_) dcol.Resize({static_cast<int>(ckk), block_rows * wo});
    for (int64_t i = begin; i < end; ++i) {
      const float* xi = x.data() + i * in_plane;
      const float* dyi = dy.data() + i * hw * cout;
      if (options_.bias) {
        ConstMapCM d(dyi, hw, cout);
        for (int o = 0; o < cout; ++o) db_t[o] += d.col(o).sum();
      }
      float* dxi = needs_input_grad_ ? dx_.data() + i * in_plane : nullptr;
      if (direct) {
        ConstMapCM d(dyi, hw, cout);
        dw.noalias() += ConstMapCM(xi, hw, ckk).transpose() * d;
        if (dxi != nullptr) MapCM(dxi, hw, ckk).noalias() = d * w.transpose();
        continue;
      }
      BackwardItemInBlocks(g, xi, dyi, cout, block_rows, w, col, dcol, dw, dxi);
    }
  });
  MapCM wg(weight.grad.data(), ckk, cout);
  for (int t = 0; t < threads; ++t) {
    wg += ConstMapCM(dw_[static_cast<size_t>(t)].data(), ckk, cout);
    if (options_.bias) {
      for (int o = 0; o < cout; ++o) bias.grad[o] += db_[static_cast<size_t>(t)][o];
    }
  }
  return dx_;
}

}  // namespace fedec::nn
