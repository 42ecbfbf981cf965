// CrashPoint: the test-only seam through which tests of the real fedec-server binary
// (tests/reliability, RELIABILITY.md C2) make it die at a chosen point of the state
// store's durability protocol. The server config key `test_crash_point = "POINT:N"`
// (flag --test-crash-point) becomes a StateStoreOptions::crash_hook that SIGKILLs the
// process the N-th time the store reaches POINT; empty (the default) installs no hook.
// Before this seam the same hook was read from an environment variable inside the store.
//
// Thread-safety: the hook may be called from any thread (its count is atomic).
#ifndef FEDEC_SERVER_CRASH_POINT_H_
#define FEDEC_SERVER_CRASH_POINT_H_

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "common/base/statusor.h"

namespace fedec::server {

// The points StateStore calls its crash hook at, in the order an upload and a round
// reach them.
inline constexpr std::string_view kCrashPoints[] = {
    "chunk_written", "chunk_synced", "upload_renamed", "generation_blob_written",
    "generation_blobs_done"};

struct CrashPointSpec {
  std::string point;  // Empty: no crash point.
  int64_t hit = 1;    // Die at the hit-th time the point is reached (1 = the first).
};

// Parses "POINT" or "POINT:N" (N >= 1); "" is no crash point. Errors name the value and
// list the known points.
StatusOr<CrashPointSpec> ParseCrashPoint(std::string_view spec);

// The hook for `spec` (null when spec.point is empty): calls `die` the spec.hit-th time it
// is called with spec.point, and never again. `die` defaults to raising SIGKILL.
std::function<void(std::string_view)> CrashPointHook(const CrashPointSpec& spec,
                                                     std::function<void()> die = nullptr);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_CRASH_POINT_H_
