#include "common/base/allocator_policy.h"

#include <malloc.h>

#include <climits>

#include "fmt/format.h"

namespace fedec::base {
namespace {

Status Set(int param, const char* name, size_t value) {
  if (value > static_cast<size_t>(INT_MAX)) {
    return InvalidArgumentError(fmt::format("{} {} is above INT_MAX", name, value));
  }
  // mallopt returns 1 on success and 0 when glibc refuses the value.
  if (mallopt(param, static_cast<int>(value)) != 1) {
    return InvalidArgumentError(fmt::format("glibc refused {} = {}", name, value));
  }
  return OkStatus();
}

}  // namespace

Status ApplyAllocatorPolicy(const AllocatorPolicy& policy) {
  RETURN_IF_ERROR(Set(M_MMAP_THRESHOLD, "M_MMAP_THRESHOLD", policy.mmap_threshold_bytes));
  RETURN_IF_ERROR(Set(M_TRIM_THRESHOLD, "M_TRIM_THRESHOLD", policy.trim_threshold_bytes));
  if (policy.max_arenas > 0) {
    RETURN_IF_ERROR(Set(M_ARENA_MAX, "M_ARENA_MAX", static_cast<size_t>(policy.max_arenas)));
  }
  return OkStatus();
}

}  // namespace fedec::base
