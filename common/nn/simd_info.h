// The SIMD instruction sets Eigen compiled the NN engine's kernels for (e.g. "SSE, SSE2"
// on baseline x86-64, "AVX512, FMA, ..." under -march=native, "ARM NEON" on aarch64),
// as reported by Eigen from inside fedec::nn, so that tools and tests see what the
// engine's own translation units were built with, not the caller's.
#ifndef FEDEC_COMMON_NN_SIMD_INFO_H_
#define FEDEC_COMMON_NN_SIMD_INFO_H_

#include <string>

namespace fedec::nn {

std::string EigenSimdInUse();

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_SIMD_INFO_H_
