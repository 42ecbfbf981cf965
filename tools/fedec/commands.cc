#include "tools/fedec/commands.h"

namespace fedec::tools {

std::span<const Command> AllCommands() {
  static const Command kCommands[] = {
      {"version", "print the versions of fedec and the libraries it was built with",
       RunVersion},
      {"blob info", "print what a weight blob holds", RunBlobInfo},
      {"blob convert", "re-encode a weight blob with another codec", RunBlobConvert},
      {"keygen", "issue or revoke a robot's pre-shared key", RunKeygen},
      {"bench mpc", "time the navigation MPC per control step (CHOLMOD vs dense LU)",
       RunBenchMpc},
  };
  return kCommands;
}

}  // namespace fedec::tools
