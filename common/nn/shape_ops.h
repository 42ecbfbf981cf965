// Stateless shape operations on NCHW tensors with their backward functions: pad/crop,
// channel concatenation, nearest-neighbour resize, global average pooling and addition.
// Backward functions take the forward's output gradient and write (or, for AddInto,
// accumulate) input gradients; they need only shapes from the forward, never its values.
//
// Thread-safety: pure functions over caller-owned tensors.
#ifndef FEDEC_COMMON_NN_SHAPE_OPS_H_
#define FEDEC_COMMON_NN_SHAPE_OPS_H_

#include "common/nn/tensor.h"

namespace fedec::nn {

// Zero-padding (positive) or cropping (negative) of the last two dimensions, PyTorch's
// F.pad(x, [left, right, top, bottom]).
struct Pad2d {
  int left = 0, right = 0, top = 0, bottom = 0;
  bool is_identity() const { return left == 0 && right == 0 && top == 0 && bottom == 0; }
};

// The padding that makes x's last two dimensions equal to ref_h x ref_w, exactly as the
// peer's fit(): dY = ref_h - h, dX = ref_w - w, pad = [dX//2, dX - dX//2, dY//2, dY - dY//2]
// with Python floor division (a difference of -1 crops one row at the top).
Pad2d FitPadding(int h, int w, int ref_h, int ref_w);

// REQUIRES: x is [N, C, H, W] and the result is non-empty.
void PadCrop2d(const Tensor& x, const Pad2d& pad, Tensor* y);
// dx has x's shape [N, C, H, W]; dy is the padded output's gradient.
void PadCrop2dBackward(const Tensor& dy, const Pad2d& pad, int h, int w, Tensor* dx);

// y = cat([a, b], dim=1). REQUIRES: equal N, H, W.
void ConcatChannels(const Tensor& a, const Tensor& b, Tensor* y);
// Splits dy into da (first ca channels) and db (the rest).
void ConcatChannelsBackward(const Tensor& dy, int ca, Tensor* da, Tensor* db);

// PyTorch's F.interpolate(mode="nearest"): source index floor(dst * in / out).
void ResizeNearest(const Tensor& x, int out_h, int out_w, Tensor* y);
void ResizeNearestBackward(const Tensor& dy, int in_h, int in_w, Tensor* dx);

// [N, C, H, W] -> [N, C], the mean of each plane.
void GlobalAvgPool(const Tensor& x, Tensor* y);
void GlobalAvgPoolBackward(const Tensor& dy, int h, int w, Tensor* dx);

// y = a + b (y may alias a or b). REQUIRES: equal shapes.
void Add(const Tensor& a, const Tensor& b, Tensor* y);
// dst += src. REQUIRES: equal element counts.
void AddInto(const Tensor& src, Tensor* dst);

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_SHAPE_OPS_H_
