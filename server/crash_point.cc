#include "server/crash_point.h"

#include <signal.h>

#include <atomic>
#include <charconv>
#include <memory>

#include "fmt/format.h"

namespace fedec::server {

StatusOr<CrashPointSpec> ParseCrashPoint(std::string_view spec) {
  CrashPointSpec out;
  if (spec.empty()) return out;
  const size_t colon = spec.rfind(':');
  out.point = std::string(spec.substr(0, colon));
  if (colon != std::string_view::npos) {
    const std::string_view n = spec.substr(colon + 1);
    auto [end, error] = std::from_chars(n.data(), n.data() + n.size(), out.hit);
    if (error != std::errc() || end != n.data() + n.size() || out.hit < 1) {
      return InvalidArgumentError(
          fmt::format("crash point '{}': '{}' is not a hit count >= 1", spec, n));
    }
  }
  for (std::string_view known : kCrashPoints) {
    if (out.point == known) return out;
  }
  return InvalidArgumentError(fmt::format("crash point '{}': unknown point '{}' (known: {})",
                                          spec, out.point, fmt::join(kCrashPoints, ", ")));
}

std::function<void(std::string_view)> CrashPointHook(const CrashPointSpec& spec,
                                                     std::function<void()> die) {
  if (spec.point.empty()) return nullptr;
  if (!die) die = [] { ::raise(SIGKILL); };
  auto hits = std::make_shared<std::atomic<int64_t>>(0);
  return [spec, die = std::move(die), hits](std::string_view point) {
    if (point != spec.point) return;
    if (hits->fetch_add(1) + 1 == spec.hit) die();
  };
}

}  // namespace fedec::server
