// CPU check: does this CPU have every instruction-set extension the binary was compiled
// for (FEDEC_ARCH, e.g. -march=x86-64-v3)?
//
// A binary built with -march=x86-64-v3 dies of SIGILL on a CPU without AVX2, at whatever
// instruction first needs it, with no word of why. Linking cpu_check_main.cc into a
// binary runs this check before the binary's other static initialisers and turns that
// crash into a message naming the missing extensions and the build option that avoids
// them.
//
// Why the interface is C-like: the check runs on CPUs that lack the extensions, so every
// instruction it executes must come from a file compiled for the x86-64 baseline. Inline
// C++ library templates (std::string, std::vector) are compiled into every file with that
// file's flags and the linker keeps one copy of each, possibly one using AVX2; plain
// arrays, strcmp and snprintf avoid that.
//
// Thread-safety: every function is pure or reads only process-wide constants.
#ifndef FEDEC_COMMON_BASE_CPU_CHECK_H_
#define FEDEC_COMMON_BASE_CPU_CHECK_H_

#include <cstddef>

namespace fedec::base {

// The extensions the rest of the binary was compiled to use (from the compiler's
// predefined macros under FEDEC_ARCH), in __builtin_cpu_supports' spelling, ending with
// nullptr. Data only (cpu_features_built.cc).
extern const char* const kBuiltCpuFeatures[];
// The -march value the binary was built with ("" for the compiler's default).
extern const char* const kBuiltCpuArch;

// Writes to `missing` (room for at least as many entries as `built` has) the entries of
// the nullptr-terminated `built` that `supports` denies, in order; returns their count.
int MissingCpuFeatures(const char* const* built, bool (*supports)(const char*),
                       const char** missing);

// Whether the running CPU has `feature` (__builtin_cpu_supports on x86-64; false for a
// name it does not know; true on other architectures, where kBuiltCpuFeatures is empty).
bool CpuSupports(const char* feature);

// Writes into `buf` (NUL-terminated, truncated to `size`) the message for a CPU that
// lacks `missing`, e.g. "fedec-robot was built for -march=x86-64-v3, but this CPU lacks
// avx2, fma: rebuild ...". Returns `buf`.
const char* FormatMissingCpuFeatures(const char* program, const char* arch,
                                     const char* const* missing, int count, char* buf,
                                     size_t size);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_CPU_CHECK_H_
