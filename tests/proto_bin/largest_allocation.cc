#include "tests/proto_bin/largest_allocation.h"

#include <atomic>
#include <cstddef>

#include "common/base/check.h"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
}

namespace {

// Constant-initialised: malloc runs before any constructor.
constinit std::atomic<bool> armed{false};
constinit std::atomic<size_t> largest_request{0};
constinit std::atomic<size_t> call_count{0};
constinit std::atomic<size_t> total_requested{0};

void Note(size_t size) {
  if (!armed.load(std::memory_order_relaxed)) return;
  call_count.fetch_add(1, std::memory_order_relaxed);
  total_requested.fetch_add(size, std::memory_order_relaxed);
  size_t seen = largest_request.load(std::memory_order_relaxed);
  while (size > seen &&
         !largest_request.compare_exchange_weak(seen, size, std::memory_order_relaxed)) {
  }
}

}  // namespace

extern "C" void* malloc(size_t size) {
  Note(size);
  return __libc_malloc(size);
}

extern "C" void* calloc(size_t n, size_t size) {
  Note(n * size);
  return __libc_calloc(n, size);
}

extern "C" void* realloc(void* p, size_t size) {
  Note(size);
  return __libc_realloc(p, size);
}

namespace fedec::testing {

AllocationWatch::AllocationWatch() {
  CHECK(!armed.load()) << "one AllocationWatch at a time";
  largest_request = 0;
  call_count = 0;
  total_requested = 0;
  armed = true;
}

AllocationWatch::~AllocationWatch() { armed = false; }

size_t AllocationWatch::largest_bytes() const { return largest_request.load(); }
size_t AllocationWatch::calls() const { return call_count.load(); }
size_t AllocationWatch::total_bytes() const { return total_requested.load(); }

}  // namespace fedec::testing
