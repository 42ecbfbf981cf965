// `fedec version [--json PATH]`: the versions fedec was built with.
#include <cstdio>
#include <string>

#include "Eigen/Core"
#include "common/base/config.h"
#include "common/base/files.h"
#include "common/nn/simd_info.h"
#include "nlohmann/json.hpp"
#include "opencv2/core/version.hpp"
#include "sodium.h"
#include "sqlite3.h"
#include "tools/fedec/commands.h"
#include "zlib.h"

namespace fedec::tools {

int RunVersion(int argc, char** argv) {
  std::string json_path;
  base::ConfigSchema schema("fedec version", "Print the versions fedec was built with.",
                            /*with_config_file=*/false);
  schema.String("json", &json_path, "also write the versions as JSON to this file");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  nlohmann::json versions = {
      {"fedec", FEDEC_VERSION},
      {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." +
                    std::to_string(EIGEN_MAJOR_VERSION) + "." +
                    std::to_string(EIGEN_MINOR_VERSION)},
      {"eigen_simd", nn::EigenSimdInUse()},  // "ARM NEON" on aarch64 (docs/arm64.md).
      {"opencv", CV_VERSION},
      {"zlib", zlibVersion()},
      {"libsodium", sodium_version_string()},
      {"sqlite", sqlite3_libversion()},
  };
  for (const auto& [name, version] : versions.items()) {
    std::printf("%-10s %s\n", name.c_str(), version.get<std::string>().c_str());
  }
  if (!json_path.empty()) {
    Status s = base::WriteFileAtomically(json_path, versions.dump(2) + "\n");
    if (!s.ok()) {
      std::fprintf(stderr, "fedec version: %s\n", s.ToString().c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace fedec::tools
