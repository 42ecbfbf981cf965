#include "common/nn/simd_info.h"

#include <gtest/gtest.h>

namespace fedec::nn {
namespace {

// The NN engine is vectorised on both architectures fedec ships for: NEON is part of
// every ARMv8-A CPU (so Eigen uses it on any aarch64 build), SSE2 of every x86-64 CPU.
TEST(EigenSimd, TheEngineUsesTheTargetsVectorUnit) {
  const std::string simd = EigenSimdInUse();
#if defined(__aarch64__)
  EXPECT_NE(simd.find("NEON"), std::string::npos) << simd;
#elif defined(__x86_64__)
  EXPECT_NE(simd.find("SSE2"), std::string::npos) << simd;
#else
  GTEST_SKIP() << "no expectation for this architecture; Eigen reports: " << simd;
#endif
}

}  // namespace
}  // namespace fedec::nn
