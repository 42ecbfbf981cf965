// im2col / col2im: the data movement that turns a convolution into one GEMM.
//
// For an image of C planes H x W, a square kernel K, stride S and zero padding P, the
// convolution's output plane is Ho x Wo with Ho = (H + 2P - K) / S + 1 (likewise Wo).
// The column matrix is row-major [C*K*K, Ho*Wo]: row (c*K + kh)*K + kw, column
// oh*Wo + ow holds image[c][oh*S - P + kh][ow*S - P + kw] (0 outside the image). Read as
// column-major it is the [Ho*Wo, C*K*K] matrix the conv layers multiply.
//
// Thread-safety: pure functions over caller-owned buffers.
#ifndef FEDEC_COMMON_NN_IM2COL_H_
#define FEDEC_COMMON_NN_IM2COL_H_

namespace fedec::nn {

struct ConvGeometry {
  int channels = 0;
  int height = 0;  // Of the image.
  int width = 0;
  int kernel = 1;
  int stride = 1;
  int padding = 0;

  int out_height() const { return (height + 2 * padding - kernel) / stride + 1; }
  int out_width() const { return (width + 2 * padding - kernel) / stride + 1; }
};

// Writes the column matrix of `image` into `col` (C*K*K*Ho*Wo floats).
void Im2Col(const ConvGeometry& g, const float* image, float* col);

// The same for output rows [row_begin, row_end) only: `col` is row-major
// [C*K*K, (row_end - row_begin)*Wo]. Convolutions work in such row blocks so that the
// column matrix stays in cache. REQUIRES: 0 <= row_begin <= row_end <= Ho.
void Im2ColRows(const ConvGeometry& g, const float* image, int row_begin, int row_end,
                float* col);

// Adds the column matrix back into `image` (C*H*W floats), the adjoint of Im2Col.
// The caller zeroes `image` first if it wants only this contribution.
void Col2ImAdd(const ConvGeometry& g, const float* col, float* image);
// The adjoint of Im2ColRows.
void Col2ImAddRows(const ConvGeometry& g, const float* col, int row_begin, int row_end,
                   float* image);

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_IM2COL_H_
