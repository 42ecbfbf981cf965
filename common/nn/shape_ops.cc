#include "common/nn/shape_ops.h"

#include <algorithm>
#include <cstring>

#include "common/base/check.h"

namespace fedec::nn {
namespace {

int FloorDiv2(int d) { return d >= 0 ? d / 2 : -((-d + 1) / 2); }

// Copies the overlap of a (h_a x w_a) plane and a (h_b x w_b) plane where b's row r is
// a's row r - top and b's column c is a's column c - left; the rest of b is zeroed.
void ShiftPlane(const float* a, int h_a, int w_a, int top, int left, float* b, int h_b,
                int w_b) {
  for (int r = 0; r < h_b; ++r) {
    float* dst = b + static_cast<long>(r) * w_b;
    const int ra = r - top;
    if (ra < 0 || ra >= h_a) {
      std::fill(dst, dst + w_b, 0.0f);
      continue;
    }
    const float* src = a + static_cast<long>(ra) * w_a;
    for (int c = 0; c < w_b; ++c) {
      const int ca = c - left;
      dst[c] = (ca >= 0 && ca < w_a) ? src[ca] : 0.0f;
    }
  }
}

}  // namespace

Pad2d FitPadding(int h, int w, int ref_h, int ref_w) {
  const int dy = ref_h - h, dx = ref_w - w;
  Pad2d p;
  p.left = FloorDiv2(dx);
  p.right = dx - p.left;
  p.top = FloorDiv2(dy);
  p.bottom = dy - p.top;
  return p;
}

void PadCrop2d(const Tensor& x, const Pad2d& pad, Tensor* y) {
  CHECK_EQ(x.rank(), 4) << ShapeString(x.shape());
  const int h = x.dim(2), w = x.dim(3);
  const int ho = h + pad.top + pad.bottom, wo = w + pad.left + pad.right;
  CHECK(ho > 0 && wo > 0) << "pad/crop of " << ShapeString(x.shape());
  y->Resize({x.dim(0), x.dim(1), ho, wo});
  const long planes = static_cast<long>(x.dim(0)) * x.dim(1);
  for (long p = 0; p < planes; ++p) {
    ShiftPlane(x.data() + p * h * w, h, w, pad.top, pad.left, y->data() + p * ho * wo, ho, wo);
  }
}

void PadCrop2dBackward(const Tensor& dy, const Pad2d& pad, int h, int w, Tensor* dx) {
  const int ho = dy.dim(2), wo = dy.dim(3);
  CHECK_EQ(ho, h + pad.top + pad.bottom);
  CHECK_EQ(wo, w + pad.left + pad.right);
  dx->Resize({dy.dim(0), dy.dim(1), h, w});
  const long planes = static_cast<long>(dy.dim(0)) * dy.dim(1);
  for (long p = 0; p < planes; ++p) {
    ShiftPlane(dy.data() + p * ho * wo, ho, wo, -pad.top, -pad.left, dx->data() + p * h * w, h,
               w);
  }
}

void ConcatChannels(const Tensor& a, const Tensor& b, Tensor* y) {
  CHECK(a.rank() == 4 && b.rank() == 4);
  CHECK(a.dim(0) == b.dim(0) && a.dim(2) == b.dim(2) && a.dim(3) == b.dim(3))
      << "concat " << ShapeString(a.shape()) << " with " << ShapeString(b.shape());
  const int n = a.dim(0), ca = a.dim(1), cb = b.dim(1);
  const long hw = static_cast<long>(a.dim(2)) * a.dim(3);
  y->Resize({n, ca + cb, a.dim(2), a.dim(3)});
  for (int i = 0; i < n; ++i) {
    float* dst = y->data() + i * (ca + cb) * hw;
    std::memcpy(dst, a.data() + i * ca * hw, sizeof(float) * ca * hw);
    std::memcpy(dst + ca * hw, b.data() + i * cb * hw, sizeof(float) * cb * hw);
  }
}

void ConcatChannelsBackward(const Tensor& dy, int ca, Tensor* da, Tensor* db) {
  const int n = dy.dim(0), cb = dy.dim(1) - ca;
  CHECK(ca > 0 && cb > 0);
  const long hw = static_cast<long>(dy.dim(2)) * dy.dim(3);
  da->Resize({n, ca, dy.dim(2), dy.dim(3)});
  db->Resize({n, cb, dy.dim(2), dy.dim(3)});
  for (int i = 0; i < n; ++i) {
    const float* src = dy.data() + i * (ca + cb) * hw;
    std::memcpy(da->data() + i * ca * hw, src, sizeof(float) * ca * hw);
    std::memcpy(db->data() + i * cb * hw, src + ca * hw, sizeof(float) * cb * hw);
  }
}

namespace {
int NearestSource(int dst, int in, int out) {
  const float scale = static_cast<float>(in) / static_cast<float>(out);
  return std::min(static_cast<int>(static_cast<float>(dst) * scale), in - 1);
}
}  // namespace

void ResizeNearest(const Tensor& x, int out_h, int out_w, Tensor* y) {
  CHECK_EQ(x.rank(), 4);
  const int h = x.dim(2), w = x.dim(3);
  y->Resize({x.dim(0), x.dim(1), out_h, out_w});
  if (h == out_h && w == out_w) {
    std::copy(x.data(), x.data() + x.size(), y->data());
    return;
  }
  const long planes = static_cast<long>(x.dim(0)) * x.dim(1);
  for (long p = 0; p < planes; ++p) {
    for (int r = 0; r < out_h; ++r) {
      const float* src = x.data() + p * h * w + static_cast<long>(NearestSource(r, h, out_h)) * w;
      float* dst = y->data() + p * out_h * out_w + static_cast<long>(r) * out_w;
      for (int c = 0; c < out_w; ++c) dst[c] = src[NearestSource(c, w, out_w)];
    }
  }
}

void ResizeNearestBackward(const Tensor& dy, int in_h, int in_w, Tensor* dx) {
  const int out_h = dy.dim(2), out_w = dy.dim(3);
  if (out_h == in_h && out_w == in_w) {
    dx->CopyFrom(dy);
    return;
  }
  dx->ResizeZero({dy.dim(0), dy.dim(1), in_h, in_w});
  const long planes = static_cast<long>(dy.dim(0)) * dy.dim(1);
  for (long p = 0; p < planes; ++p) {
    for (int r = 0; r < out_h; ++r) {
      float* dst = dx->data() + p * in_h * in_w +
                   static_cast<long>(NearestSource(r, in_h, out_h)) * in_w;
      const float* src = dy.data() + p * out_h * out_w + static_cast<long>(r) * out_w;
      for (int c = 0; c < out_w; ++c) dst[NearestSource(c, in_w, out_w)] += src[c];
    }
  }
}

void GlobalAvgPool(const Tensor& x, Tensor* y) {
  CHECK_EQ(x.rank(), 4);
  const long hw = static_cast<long>(x.dim(2)) * x.dim(3);
  y->Resize({x.dim(0), x.dim(1)});
  for (long p = 0; p < y->size(); ++p) {
    double s = 0.0;
    for (long j = 0; j < hw; ++j) s += x[p * hw + j];
    (*y)[p] = static_cast<float>(s / static_cast<double>(hw));
  }
}

void GlobalAvgPoolBackward(const Tensor& dy, int h, int w, Tensor* dx) {
  const long hw = static_cast<long>(h) * w;
  dx->Resize({dy.dim(0), dy.dim(1), h, w});
  for (long p = 0; p < dy.size(); ++p) {
    const float g = dy[p] / static_cast<float>(hw);
    std::fill(dx->data() + p * hw, dx->data() + (p + 1) * hw, g);
  }
}

void Add(const Tensor& a, const Tensor& b, Tensor* y) {
  CHECK(a.shape() == b.shape()) << ShapeString(a.shape()) << " + " << ShapeString(b.shape());
  if (y != &a && y != &b) y->Resize(a.shape());
  const float* pa = a.data();
  const float* pb = b.data();
  float* py = y->data();
  const int64_t n = a.size();
  for (int64_t i = 0; i < n; ++i) py[i] = pa[i] + pb[i];
}

void AddInto(const Tensor& src, Tensor* dst) {
  CHECK_EQ(src.size(), dst->size());
  CHECK(src.data() != dst->data());
  const float* __restrict s = src.data();
  float* __restrict d = dst->data();
  const int64_t n = src.size();
  for (int64_t i = 0; i < n; ++i) d[i] += s[i];
}

}  // namespace fedec::nn
