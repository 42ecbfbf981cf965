// RELIABILITY.md E1-E2 in the runner's table: tests/deploy/systemd_units_test.sh (verify
// with no output, offline exposure <= 2.0) run on deploy/systemd; E3 (fake NOTIFY_SOCKET,
// READY after recovery) is every LiveServer start here, and E4 is in the crash suite.
#include <regex>

#include "common/base/shell_command.h"
#include "tests/reliability/suites.h"

namespace fedec::reliability {

void RunSystemdSuite(const RunOptions&, Report& report) {
  const std::string source = FEDEC_SOURCE_DIR, build = FEDEC_BINARY_DIR;
  const std::string command = "bash " + source + "/tests/deploy/systemd_units_test.sh " + source +
                              "/deploy/systemd " + build + " 2>&1";
  const base::ShellResult run = base::RunShell(command);
  const std::string& out = run.output;
  const int status = run.exit_code;
  if (out.find("systemd-analyze: command not found") != std::string::npos) {
    report.Skip("E1/E2", "systemd-analyze is not installed");
    return;
  }
  report.Check(status == 0, "E1/E2: systemd_units_test.sh passes:\n" + out);
  std::string scores;
  std::regex score("exposure level for ([^:]+): ([0-9.]+)");
  for (std::sregex_iterator it(out.begin(), out.end(), score), end; it != end; ++it) {
    scores += fmt::format("{} {}; ", (*it)[1].str(), (*it)[2].str());
  }
  report.Figure("systemd", fmt::format("`systemd-analyze security --offline=yes` exposure: {}"
                                       "verify output empty: {}; READY=1 awaited through a fake "
                                       "NOTIFY_SOCKET at every server start of this run",
                                       scores, status == 0 ? "yes" : "NO"));
}

}  // namespace fedec::reliability
