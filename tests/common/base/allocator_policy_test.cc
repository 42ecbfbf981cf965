#include "common/base/allocator_policy.h"

#include <malloc.h>

#include <cstdlib>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

// Blocks glibc serves with their own mapping right now (mallinfo2's hblks).
size_t MappedBlocks() { return mallinfo2().hblks; }

// Whether a block of `bytes` gets its own mapping under the current policy.
bool GetsOwnMapping(size_t bytes) {
  const size_t before = MappedBlocks();
  void* block = std::malloc(bytes);
  // The compiler may drop a malloc/free pair it can see through; it cannot see past this.
  asm volatile("" : : "r"(block) : "memory");
  const bool mapped = MappedBlocks() > before;
  std::free(block);
  return mapped;
}

TEST(AllocatorPolicy, BlocksBelowTheThresholdComeFromTheArenaAndAboveItAreMapped) {
  ASSERT_TRUE(
      ApplyAllocatorPolicy({.mmap_threshold_bytes = 256u << 10, .trim_threshold_bytes = 512u << 10})
          .ok());
  EXPECT_TRUE(GetsOwnMapping(1u << 20)) << "1 MiB over a 256 KiB threshold";
  ASSERT_TRUE(ApplyAllocatorPolicy(AllocatorPolicy{}).ok());
  EXPECT_FALSE(GetsOwnMapping(1u << 20)) << "1 MiB under the default 32 MiB threshold";
  EXPECT_TRUE(GetsOwnMapping(48u << 20)) << "48 MiB over it";
}

TEST(AllocatorPolicy, ValuesGlibcCannotTakeAreRefusedByName) {
  struct Case {
    AllocatorPolicy policy;
    const char* named;
  };
  const Case cases[] = {
      {{.mmap_threshold_bytes = size_t{1} << 40}, "M_MMAP_THRESHOLD"},
      {{.trim_threshold_bytes = size_t{1} << 40}, "M_TRIM_THRESHOLD"},
  };
  for (const Case& c : cases) {
    Status s = ApplyAllocatorPolicy(c.policy);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.named;
    EXPECT_NE(s.message().find(c.named), std::string_view::npos) << s;
  }
  ASSERT_TRUE(ApplyAllocatorPolicy(AllocatorPolicy{}).ok());
}

}  // namespace
}  // namespace fedec::base
