// Shutdown signals: SIGTERM and SIGINT only set a flag and wake the main loop through an
// eventfd (Redis's rule: a signal handler does nothing else), and SIGPIPE is ignored so
// that a peer closing a socket is an EPIPE error, not a dead daemon.
//
// Thread-safety: install once from main before starting threads; ShutdownRequested and
// ShutdownEventFd may then be used from any thread.
#ifndef FEDEC_COMMON_BASE_SHUTDOWN_H_
#define FEDEC_COMMON_BASE_SHUTDOWN_H_

#include "common/base/status.h"

namespace fedec::base {

// Installs the handlers. Returns an error if the eventfd or sigaction fails.
Status InstallShutdownHandlers();

// True once SIGTERM or SIGINT arrived (or RequestShutdown was called).
bool ShutdownRequested();

// Readable once shutdown was requested: add it to the main loop's poll set.
// REQUIRES: InstallShutdownHandlers succeeded.
int ShutdownEventFd();

// Requests shutdown from code (as the signal would).
void RequestShutdown();

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_SHUTDOWN_H_
