// Report: what a reliability run found: pass/fail checks (each names what was tried and
// what was seen) and the "Figures to report" of RELIABILITY.md, one line per area, printed
// as a table at the end and optionally written as JSON.
//
// Thread-safety: not thread-safe; the runner's main thread owns it.
#ifndef FEDEC_TESTS_RELIABILITY_REPORT_H_
#define FEDEC_TESTS_RELIABILITY_REPORT_H_

#include <string>
#include <vector>

#include "fmt/format.h"

namespace fedec::reliability {

class Report {
 public:
  // Records a pass criterion; a false one makes the run fail. Returns `ok`.
  bool Check(bool ok, const std::string& what);
  // Records a figure (RELIABILITY.md "Figures to report") under its area.
  void Figure(const std::string& area, const std::string& text);
  // A case that could not run here (for example no network namespaces) and why.
  void Skip(const std::string& what, const std::string& why);

  int failures() const { return failures_; }
  int checks() const { return checks_; }
  // The figures table and the failed checks, for stdout.
  std::string Summary() const;
  std::string ToJson(const std::string& mode, double wall_s) const;

 private:
  struct Line {
    std::string area;
    std::string text;
  };
  std::vector<Line> figures_;
  std::vector<std::string> failed_;
  std::vector<std::string> skipped_;
  int checks_ = 0;
  int failures_ = 0;
};


}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_REPORT_H_
