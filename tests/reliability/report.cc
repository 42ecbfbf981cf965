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

}  // namespace fedec::reliability
