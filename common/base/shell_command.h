// RunShell: runs one command line through /bin/sh -c and collects its standard output,
// for the code that drives system tools by their command lines (ip, tc, nft in
// testing::VethNamespace and its test, systemd-analyze in the reliability suite). Standard
// error is the caller's to redirect in the command (e.g. "2>/dev/null", "2>&1").
//
// Thread-safety: thread-safe (popen per call); the command runs with this process's
// environment and working directory.
#ifndef FEDEC_COMMON_BASE_SHELL_COMMAND_H_
#define FEDEC_COMMON_BASE_SHELL_COMMAND_H_

#include <string>

namespace fedec::base {

struct ShellResult {
  std::string output;   // Everything the command wrote to its standard output.
  int exit_code = -1;   // Its exit status; -1 when it could not be run or was killed.
  bool ok() const { return exit_code == 0; }
};

ShellResult RunShell(const std::string& command);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_SHELL_COMMAND_H_
