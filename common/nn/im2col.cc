#include "common/nn/im2col.h"

#include <algorithm>
#include <cstring>

namespace fedec::nn {
namespace {

// The range [lo, hi) of output positions whose input index o*S - P + k lies in [0, n).
inline void ValidRange(int n, int out, int k, int stride, int padding, int* lo, int* hi) {
  // o*S >= P - k  and  o*S < n + P - k.
  const int a = padding - k;
  *lo = a <= 0 ? 0 : (a + stride - 1) / stride;
  const int b = n + padding - k;  // o*S < b
  *hi = b <= 0 ? 0 : std::min(out, (b + stride - 1) / stride);
  if (*hi < *lo) *hi = *lo;
}

}  // namespace

void Im2Col(const ConvGeometry& g, const float* image, float* col) {
  Im2ColRows(g, image, 0, g.out_height(), col);
}

void Col2ImAdd(const ConvGeometry& g, const float* col, float* image) {
  Col2ImAddRows(g, col, 0, g.out_height(), image);
}

void Im2ColRows(const ConvGeometry& g, const float* image, int row_begin, int row_end,
                float* col) {
  const int ho = g.out_height(), wo = g.out_width();
  const int k = g.kernel, s = g.stride, p = g.padding;
  const int rows = row_end - row_begin;
  for (int c = 0; c < g.channels; ++c) {
    const float* plane = image + static_cast<long>(c) * g.height * g.width;
    for (int kh = 0; kh < k; ++kh) {
      int oh_lo, oh_hi;
      ValidRange(g.height, ho, kh, s, p, &oh_lo, &oh_hi);
      oh_lo = std::clamp(oh_lo, row_begin, row_end);
      oh_hi = std::clamp(oh_hi, oh_lo, row_end);
      for (int kw = 0; kw < k; ++kw) {
        int ow_lo, ow_hi;
        ValidRange(g.width, wo, kw, s, p, &ow_lo, &ow_hi);
        float* row = col + (static_cast<long>(c * k + kh) * k + kw) * rows * wo;
        std::memset(row, 0, sizeof(float) * static_cast<size_t>((oh_lo - row_begin) * wo));
        for (int oh = oh_lo; oh < oh_hi; ++oh) {
          float* dst = row + static_cast<long>(oh - row_begin) * wo;
          const float* src = plane + static_cast<long>(oh * s - p + kh) * g.width + (kw - p);
          for (int ow = 0; ow < ow_lo; ++ow) dst[ow] = 0.0f;
          if (s == 1) {
            std::memcpy(dst + ow_lo, src + ow_lo, sizeof(float) * (ow_hi - ow_lo));
          } else {
            for (int ow = ow_lo; ow < ow_hi; ++ow) dst[ow] = src[ow * s];
          }
          for (int ow = ow_hi; ow < wo; ++ow) dst[ow] = 0.0f;
        }
        std::memset(row + static_cast<long>(oh_hi - row_begin) * wo, 0,
                    sizeof(float) * static_cast<size_t>((row_end - oh_hi) * wo));
      }
    }
  }
}

void Col2ImAddRows(const ConvGeometry& g, const float* col, int row_begin, int row_end,
                   float* image) {
  const int ho = g.out_height(), wo = g.out_width();
  const int k = g.kernel, s = g.stride, p = g.padding;
  const int rows = row_end - row_begin;
  for (int c = 0; c < g.channels; ++c) {
    float* plane = image + static_cast<long>(c) * g.height * g.width;
    for (int kh = 0; kh < k; ++kh) {
      int oh_lo, oh_hi;
      ValidRange(g.height, ho, kh, s, p, &oh_lo, &oh_hi);
      oh_lo = std::clamp(oh_lo, row_begin, row_end);
      oh_hi = std::clamp(oh_hi, oh_lo, row_end);
      for (int kw = 0; kw < k; ++kw) {
        int ow_lo, ow_hi;
        ValidRange(g.width, wo, kw, s, p, &ow_lo, &ow_hi);
        const float* row = col + (static_cast<long>(c * k + kh) * k + kw) * rows * wo;
        for (int oh = oh_lo; oh < oh_hi; ++oh) {
          const float* src = row + static_cast<long>(oh - row_begin) * wo;
          float* dst = plane + static_cast<long>(oh * s - p + kh) * g.width + (kw - p);
          if (s == 1) {
            for (int ow = ow_lo; ow < ow_hi; ++ow) dst[ow] += src[ow];
          } else {
            for (int ow = ow_lo; ow < ow_hi; ++ow) dst[ow * s] += src[ow];
          }
        }
      }
    }
  }
}

}  // namespace fedec::nn
