// fedec-server: the Fed-EC server daemon (systemd Type=notify).
#include <malloc.h>

#include <cstdio>

#include "common/base/config.h"
#include "common/base/log.h"
#include "common/base/service_notifier.h"
#include "common/base/shutdown.h"
#include "server/server_config.h"
#include "server/server_daemon.h"

namespace {

// Allocations from this size up get their own mapping, returned to the kernel on free.
// glibc's default threshold (128 KiB) rises to the size of every large block freed, so
// after the first round the 64 KiB-4 MiB chunk and frame buffers of each connection
// thread came from its arena and stayed there, so the soak's RSS drifted with the moment
// of sampling; this and a trim after every round hold it flat (docs/reliability.md, Soak
// and bug 3).
constexpr int kMmapThresholdBytes = 256 * 1024;
// Connection threads share two arenas instead of one each (glibc's default is up to
// 8 x cores): each arena keeps its own free fragments, which malloc_trim cannot return
// while live blocks sit between them. The threads mostly wait on sockets and fsync.
constexpr int kMaxArenas = 2;

}  // namespace

int main(int argc, char** argv) {
  using namespace fedec;
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_ARENA_MAX, kMaxArenas);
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
