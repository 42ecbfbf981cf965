// fedec-server: the Fed-EC server daemon.
#include <cstdio>

#include "common/base/config.h"
#include "common/base/log.h"
#include "server/server_config.h"

int main(int argc, char** argv) {
  using namespace fedec;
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
  base::Logger().Error(
      "configuration is valid, but the federation loop is not built yet; nothing to run");
  return 1;
}
