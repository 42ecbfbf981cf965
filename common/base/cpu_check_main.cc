// Linked into every fedec binary (not into the libraries): runs the CPU check before the
// binary's other static initialisers, which may already use the extensions it was built
// for. Compiled for the x86-64 baseline, like cpu_check.cc (common/base/CMakeLists.txt).
#include <errno.h>
#include <unistd.h>

#include <cstring>

#include "common/base/cpu_check.h"

namespace {

__attribute__((constructor(101))) void CheckCpuBeforeAnythingElse() {
  const char* missing[64];
  const int count = fedec::base::MissingCpuFeatures(fedec::base::kBuiltCpuFeatures,
                                                    fedec::base::CpuSupports, missing);
  if (count == 0) return;
  char message[1024];
  fedec::base::FormatMissingCpuFeatures(program_invocation_short_name,
                                        fedec::base::kBuiltCpuArch, missing, count, message,
                                        sizeof message);
  (void)!write(STDERR_FILENO, message, std::strlen(message));
  _exit(1);
}

}  // namespace
