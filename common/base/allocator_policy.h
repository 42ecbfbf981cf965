// AllocatorPolicy: the glibc malloc settings of a process that allocates and frees many
// model-sized blocks (0.25-32 MiB: frames, chunk and inflate buffers, decoded tensors).
//
// glibc serves a block at or above M_MMAP_THRESHOLD with a fresh mapping and unmaps it on
// free, so every such buffer pays one page fault per 4 KiB page it touches, and its munmap
// a TLB shootdown. On a paravirtualised guest a fault costs tens of microseconds: a server
// that mapped every block over 256 KiB spent most of its CPU in the kernel's fault path
// (docs/fleet.md). Below the threshold a freed block stays in its arena for the next
// allocation of about its size, touched once. What the arenas keep free between rounds
// goes back to the kernel with malloc_trim(0) (fedec-server calls it after every round),
// so RSS still follows what the process holds once a round is done.
//
// Thread-safety: ApplyAllocatorPolicy at the start of main, before other threads run.
#ifndef FEDEC_COMMON_BASE_ALLOCATOR_POLICY_H_
#define FEDEC_COMMON_BASE_ALLOCATOR_POLICY_H_

#include <cstddef>

#include "common/base/status.h"

namespace fedec::base {

struct AllocatorPolicy {
  // Blocks from this size up get their own mapping (glibc's dynamic threshold stops).
  size_t mmap_threshold_bytes = 32u << 20;
  // Free memory at the top of an arena above this is returned when a block is freed;
  // below it, kept for the next allocation. malloc_trim(0) returns the free pages inside
  // every arena and the main arena's top, but not the top of a thread arena's heap.
  size_t trim_threshold_bytes = 64u << 20;
  // Arenas shared by the threads (0: glibc's default, up to 8 per core). Fewer arenas
  // share their free blocks, which one arena per thread would each keep apart; with one,
  // malloc_trim(0) returns everything free.
  int max_arenas = 0;
};

// Applies `policy` with mallopt; an error names the setting glibc refused.
Status ApplyAllocatorPolicy(const AllocatorPolicy& policy);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_ALLOCATOR_POLICY_H_
