// AllocationWatch: a malloc hook for tests (RELIABILITY.md A1, "no allocation above the
// cap, checked with a malloc hook"). The test binary that links largest_allocation.cc
// interposes malloc, calloc and realloc (forwarding to glibc's own __libc_* functions;
// operator new, std::string and std::vector allocate through malloc), and while a watch
// is alive every call, from any thread, is counted and the largest request remembered.
// Requests through posix_memalign / aligned_alloc (over-aligned new) are not seen.
//
// Thread-safety: one watch at a time; the counters are atomics, safe from any thread.
#ifndef FEDEC_TESTS_PROTO_BIN_LARGEST_ALLOCATION_H_
#define FEDEC_TESTS_PROTO_BIN_LARGEST_ALLOCATION_H_

#include <cstddef>

namespace fedec::testing {

class AllocationWatch {
 public:
  AllocationWatch();  // Arms the hook, counters at 0.
  ~AllocationWatch();  // Disarms it.
  AllocationWatch(const AllocationWatch&) = delete;
  AllocationWatch& operator=(const AllocationWatch&) = delete;

  size_t largest_bytes() const;  // The largest single request since arming.
  size_t calls() const;
  size_t total_bytes() const;
};

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_PROTO_BIN_LARGEST_ALLOCATION_H_
