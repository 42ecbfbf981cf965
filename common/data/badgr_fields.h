// The text encoding of the BADGR extension columns of data.csv (see FORMAT.md):
//   actions    "v0:w0;v1:w1;...;vH-1:wH-1"  (v m/s, omega rad/s, shortest round-trip
//                                           decimal of each float32)
//   collision  H characters '0'/'1', non-decreasing ("00011111")
//   done       H characters '0'/'1', non-decreasing
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_DATA_BADGR_FIELDS_H_
#define FEDEC_COMMON_DATA_BADGR_FIELDS_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::data {

inline constexpr size_t kMaxActionSteps = 64;

std::string FormatActions(const std::vector<std::array<float, 2>>& actions);
std::string FormatFlags(const std::vector<uint8_t>& flags);

// Errors name the offending text; values must be finite, 1..kMaxActionSteps steps.
StatusOr<std::vector<std::array<float, 2>>> ParseActions(std::string_view text);
// Errors: a character other than '0'/'1', a 1 followed by a 0, a wrong length.
StatusOr<std::vector<uint8_t>> ParseFlags(std::string_view text, size_t steps);

}  // namespace fedec::data

#endif  // FEDEC_COMMON_DATA_BADGR_FIELDS_H_
