// FlopCounter: the floating-point work of the layers' matrix products, process-wide, so
// that a tool can report the FLOP count of a training step (`fedec bench train`) and a
// user can turn a CPU's published GFLOP/s into an expected step time.
//
// Convention: 2 FLOP per multiply-add, as in published peak figures. Conv2d,
// ConvTranspose2d, Linear and Lstm add the 2*M*N*K of each matrix product they run, once
// per Forward or Backward call (computed from the shapes, not by timing). Element-wise
// work (bias adds, activations, batch norm, pooling, losses, the optimizer) is not
// counted: the count is a lower bound of the step's arithmetic and the part that GEMM
// peak figures describe.
//
// Thread-safety: AddFlops may be called from any thread (a relaxed atomic add).
#ifndef FEDEC_COMMON_NN_FLOP_COUNTER_H_
#define FEDEC_COMMON_NN_FLOP_COUNTER_H_

#include <cstdint>

namespace fedec::nn {

void AddFlops(int64_t flops);
// 2*m*n*k: the FLOP of an [m x k] by [k x n] product.
inline int64_t GemmFlops(int64_t m, int64_t n, int64_t k) { return 2 * m * n * k; }
int64_t FlopsCounted();
void ResetFlopCounter();

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_FLOP_COUNTER_H_
