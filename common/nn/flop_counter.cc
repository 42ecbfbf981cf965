#include "common/nn/flop_counter.h"

#include <atomic>

namespace fedec::nn {
namespace {

std::atomic<int64_t> g_flops{0};

}  // namespace

void AddFlops(int64_t flops) { g_flops.fetch_add(flops, std::memory_order_relaxed); }
int64_t FlopsCounted() { return g_flops.load(std::memory_order_relaxed); }
void ResetFlopCounter() { g_flops.store(0, std::memory_order_relaxed); }

}  // namespace fedec::nn
