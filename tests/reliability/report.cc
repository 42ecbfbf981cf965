#include "tests/reliability/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "nlohmann/json.hpp"

namespace fedec::reliability {

bool Report::Check(bool ok, const std::string& what) {
  ++checks_;
  if (!ok) {
    ++failures_;
    failed_.push_back(what);
    std::fprintf(stderr, "FAILED: %s\n", what.c_str());
  }
  return ok;
}

void Report::Figure(const std::string& area, const std::string& text) {
  figures_.push_back({area, text});
  std::fprintf(stderr, "[%s] %s\n", area.c_str(), text.c_str());
}

void Report::Skip(const std::string& what, const std::string& why) {
  skipped_.push_back(what + ": " + why);
  std::fprintf(stderr, "SKIPPED: %s: %s\n", what.c_str(), why.c_str());
}

std::string Report::Summary() const {
  std::string out = "| Area | Figure |\n|---|---|\n";
  for (const Line& l : figures_) out += fmt::format("| {} | {} |\n", l.area, l.text);
  for (const std::string& s : skipped_) out += fmt::format("skipped: {}\n", s);
  for (const std::string& f : failed_) out += fmt::format("FAILED: {}\n", f);
  out += fmt::format("{} checks, {} failed\n", checks_, failures_);
  return out;
}

std::string Report::ToJson(const std::string& mode, double wall_s) const {
  nlohmann::json figures = nlohmann::json::array();
  for (const Line& l : figures_) figures.push_back({{"area", l.area}, {"figure", l.text}});
  nlohmann::json j = {{"mode", mode},       {"wall_s", wall_s},   {"checks", checks_},
                      {"failures", failed_}, {"skipped", skipped_}, {"figures", figures}};
  return j.dump(2);
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double rank = p * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (values[hi] - values[lo]) * (rank - static_cast<double>(lo));
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return 0;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

}  // namespace fedec::reliability
