// fedec-server: the Fed-EC server daemon (systemd Type=notify).
#include <cstdio>

#include "common/base/allocator_policy.h"
#include "common/base/config.h"
#include "common/base/log.h"
#include "common/base/service_notifier.h"
#include "common/base/shutdown.h"
#include "server/server_config.h"
#include "server/server_daemon.h"

namespace {

// Blocks under 32 MiB (frames, chunk and inflate buffers, decoded uploads: 0.25-8 MiB for
// the presets a fleet runs) are reused from the arena instead of being mapped afresh, and
// after every round malloc_trim(0) gives what the arena holds free back
// (common/base/allocator_policy.h). The threshold was 256 KiB: with glibc's default one
// (128 KiB, rising to the largest block freed) the soak's RSS between rounds had drifted
// with the moment of sampling (docs/reliability.md, bugs 3 and 8), but mapping every block
// cost a page fault per 4 KiB touched, which on a paravirtualised guest was most of the
// server's CPU at 1,000 robots (docs/fleet.md). One arena for every thread: malloc_trim
// cannot return the top of a thread arena's heap (with two, an idle server kept 40 MiB
// free and resident and the long soak drifted +5.0 %), and the workers mostly wait on
// sockets and syncs, so they rarely contend for it.
constexpr fedec::base::AllocatorPolicy kAllocatorPolicy{.max_arenas = 1};

}  // namespace

int main(int argc, char** argv) {
  using namespace fedec;
  if (Status s = base::ApplyAllocatorPolicy(kAllocatorPolicy); !s.ok()) {
    std::fprintf(stderr, "fedec-server: %s\n", s.ToString().c_str());
    return 1;
  }
  server::ServerConfig config;
  base::ConfigSchema schema("fedec-server",
                            "The Fed-EC server daemon: clusters robots by their mean "
                            "embeddings and averages their models per cluster.");
  server::RegisterServerConfig(schema, &config);
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "fedec-server: %s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  if (Status s = server::ValidateServerConfig(config); !s.ok()) {
    std::fprintf(stderr, "fedec-server: %s\n", s.ToString().c_str());
    return 2;
  }
  base::InitLogging("fedec-server", *base::ParseLogLevel(config.log_level));
  base::Logger log;
  if (Status s = base::InstallShutdownHandlers(); !s.ok()) {
    log.Error("{}", s.ToString());
    return 1;
  }
  base::ServiceNotifier notifier(base::Clock::Real());
  StatusOr<std::unique_ptr<server::ServerDaemon>> daemon =
      server::ServerDaemon::Start(config, base::Clock::Real());
  if (!daemon.ok()) {
    log.Error("cannot start: {}", daemon.status().ToString());
    return 1;
  }
  Status s = (*daemon)->Run(&notifier);
  daemon->reset();
  if (!s.ok()) {
    log.Error("stopped on error: {}", s.ToString());
    return 1;
  }
  log.Info("stopped cleanly");
  return 0;
}
