// The extensions this build targets, read from the compiler's predefined macros. This
// file is compiled with the binary's own -march (FEDEC_ARCH) and holds only data, so no
// instruction of those extensions runs here.
#include "common/base/cpu_check.h"

namespace fedec::base {

const char* const kBuiltCpuFeatures[] = {
#ifdef __SSE3__
    "sse3",
#endif
#ifdef __SSSE3__
    "ssse3",
#endif
#ifdef __SSE4_1__
    "sse4.1",
#endif
#ifdef __SSE4_2__
    "sse4.2",
#endif
#ifdef __POPCNT__
    "popcnt",
#endif
#ifdef __AVX__
    "avx",
#endif
#ifdef __AVX2__
    "avx2",
#endif
#ifdef __FMA__
    "fma",
#endif
#ifdef __BMI__
    "bmi",
#endif
#ifdef __BMI2__
    "bmi2",
#endif
#ifdef __AVX512F__
    "avx512f",
#endif
#ifdef __AVX512BW__
    "avx512bw",
#endif
#ifdef __AVX512DQ__
    "avx512dq",
#endif
#ifdef __AVX512VL__
    "avx512vl",
#endif
#ifdef __AVX512VNNI__
    "avx512vnni",
#endif
#ifdef __AVX512BF16__
    "avx512bf16",
#endif
    nullptr,
};

#ifdef FEDEC_BUILT_FOR_ARCH
const char* const kBuiltCpuArch = FEDEC_BUILT_FOR_ARCH;
#else
const char* const kBuiltCpuArch = "";
#endif

}  // namespace fedec::base
