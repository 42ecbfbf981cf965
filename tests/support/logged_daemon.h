// StartLoggedDaemon: a daemon (fedec-server, fedec-robot) run beside the program that
// starts it, for benches and experiments that need no fake systemd (DaemonProcess has
// one): stdout and stderr appended to one log file, and `death_signal` sent to it by the
// kernel when the starting thread dies (SIGTERM: a clean shutdown, so a robot saves its
// state), destructors or not. LogFileTail quotes the end of such a log in error messages.
//
// Thread-safety: StartLoggedDaemon as ChildProcess::Start; LogFileTail is pure.
#ifndef FEDEC_TESTS_SUPPORT_LOGGED_DAEMON_H_
#define FEDEC_TESTS_SUPPORT_LOGGED_DAEMON_H_

#include <signal.h>

#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "tests/support/child_process.h"

namespace fedec::testing {

// argv[0] is the binary. Errors as ChildProcess::Start.
StatusOr<ChildProcess> StartLoggedDaemon(std::vector<std::string> argv,
                                         const std::string& log_path,
                                         int death_signal = SIGTERM);

// The last `max_lines` lines of the file at `path`, each ending in '\n'; "" when it cannot
// be read.
std::string LogFileTail(const std::string& path, int max_lines = 5);

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_LOGGED_DAEMON_H_
