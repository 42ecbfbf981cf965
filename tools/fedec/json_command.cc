#include "tools/fedec/json_command.h"

#include <cstdio>

#include "common/base/files.h"

namespace fedec::tools {

int RunJsonCommand(const char* command, base::ConfigSchema& schema, int argc, char** argv,
                   const std::string* json_path,
                   const std::function<StatusOr<nlohmann::json>()>& run) {
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  StatusOr<nlohmann::json> out = run();
  if (!out.ok()) {
    std::fprintf(stderr, "%s: %s\n", command, out.status().ToString().c_str());
    return 1;
  }
  std::printf("%s\n", out->dump(2).c_str());
  if (!json_path->empty()) {
    if (Status s = base::WriteFileAtomically(*json_path, out->dump(2) + "\n"); !s.ok()) {
      std::fprintf(stderr, "%s: %s\n", command, s.ToString().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace fedec::tools
