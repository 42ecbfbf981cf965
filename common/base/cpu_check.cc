#include "common/base/cpu_check.h"

#include <cstdio>
#include <cstring>

namespace fedec::base {

int MissingCpuFeatures(const char* const* built, bool (*supports)(const char*),
                       const char** missing) {
  int count = 0;
  for (const char* const* f = built; *f != nullptr; ++f) {
    if (!supports(*f)) missing[count++] = *f;
  }
  return count;
}

bool CpuSupports(const char* feature) {
#if defined(__x86_64__)
  __builtin_cpu_init();
  // __builtin_cpu_supports takes a string literal only, hence the table.
#define FEDEC_CPU_FEATURE(name) \
  if (std::strcmp(feature, name) == 0) return __builtin_cpu_supports(name);
  FEDEC_CPU_FEATURE("sse3")
  FEDEC_CPU_FEATURE("ssse3")
  FEDEC_CPU_FEATURE("sse4.1")
  FEDEC_CPU_FEATURE("sse4.2")
  FEDEC_CPU_FEATURE("popcnt")
  FEDEC_CPU_FEATURE("avx")
  FEDEC_CPU_FEATURE("avx2")
  FEDEC_CPU_FEATURE("fma")
  FEDEC_CPU_FEATURE("bmi")
  FEDEC_CPU_FEATURE("bmi2")
  FEDEC_CPU_FEATURE("avx512f")
  FEDEC_CPU_FEATURE("avx512bw")
  FEDEC_CPU_FEATURE("avx512dq")
  FEDEC_CPU_FEATURE("avx512vl")
  FEDEC_CPU_FEATURE("avx512vnni")
  FEDEC_CPU_FEATURE("avx512bf16")
#undef FEDEC_CPU_FEATURE
  return false;
#else
  (void)feature;
  return true;
#endif
}

const char* FormatMissingCpuFeatures(const char* program, const char* arch,
                                     const char* const* missing, int count, char* buf,
                                     size_t size) {
  size_t used = static_cast<size_t>(
      std::snprintf(buf, size, "%s was built for -march=%s, but this CPU lacks ", program,
                    *arch ? arch : "(the compiler's default)"));
  for (int i = 0; i < count && used < size; ++i) {
    used += static_cast<size_t>(
        std::snprintf(buf + used, size - used, "%s%s", i ? ", " : "", missing[i]));
  }
  if (used < size) {
    std::snprintf(buf + used, size - used,
                  ": rebuild fedec with -DFEDEC_ARCH=native on this machine, or with "
                  "-DFEDEC_ARCH=x86-64-v2 for older CPUs (README, Building)\n");
  }
  return buf;
}

}  // namespace fedec::base
