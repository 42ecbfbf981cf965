#include "common/data/badgr_fields.h"

#include <charconv>
#include <cmath>

#include "fmt/format.h"

namespace fedec::data {
namespace {

void AppendFloat(float x, std::string* out) {
  char buf[32];
  auto result = std::to_chars(buf, buf + sizeof(buf), x);
  out->append(buf, result.ptr);
}

StatusOr<float> ParseFloat(std::string_view text) {
  float x = 0;
  auto result = std::from_chars(text.data(), text.data() + text.size(), x);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !std::isfinite(x)) {
    return InvalidArgumentError(fmt::format("'{}' is not a finite number", text));
  }
  return x;
}

}  // namespace

std::string FormatActions(const std::vector<std::array<float, 2>>& actions) {
  std::string out;
  for (size_t t = 0; t < actions.size(); ++t) {
    if (t > 0) out += ';';
    AppendFloat(actions[t][0], &out);
    out += ':';
    AppendFloat(actions[t][1], &out);
  }
  return out;
}

std::string FormatFlags(const std::vector<uint8_t>& flags) {
  std::string out;
  for (uint8_t f : flags) out += f ? '1' : '0';
  return out;
}

StatusOr<std::vector<std::array<float, 2>>> ParseActions(std::string_view text) {
  std::vector<std::array<float, 2>> actions;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(';', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view step = text.substr(start, end - start);
    size_t colon = step.find(':');
    if (colon == std::string_view::npos) {
      return InvalidArgumentError(
          fmt::format("action step {} '{}' is not 'v:omega'", actions.size(), step));
    }
    ASSIGN_OR_RETURN(float v, ParseFloat(step.substr(0, colon)));
    ASSIGN_OR_RETURN(float w, ParseFloat(step.substr(colon + 1)));
    actions.push_back({v, w});
    if (actions.size() > kMaxActionSteps) {
      return InvalidArgumentError(fmt::format("more than {} action steps", kMaxActionSteps));
    }
    start = end + 1;
  }
  return actions;
}

StatusOr<std::vector<uint8_t>> ParseFlags(std::string_view text, size_t steps) {
  if (text.size() != steps) {
    return InvalidArgumentError(
        fmt::format("'{}' has {} flags, the actions have {} steps", text, text.size(), steps));
  }
  std::vector<uint8_t> flags;
  for (char c : text) {
    if (c != '0' && c != '1') {
      return InvalidArgumentError(fmt::format("'{}': flag '{}' is not 0 or 1", text, c));
    }
    if (!flags.empty() && flags.back() == 1 && c == '0') {
      return InvalidArgumentError(fmt::format("'{}': flags must not go back from 1 to 0", text));
    }
    flags.push_back(c == '1' ? 1 : 0);
  }
  return flags;
}

}  // namespace fedec::data
