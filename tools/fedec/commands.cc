#include "tools/fedec/commands.h"

namespace fedec::tools {

std::span<const Command> AllCommands() {
  static const Command kCommands[] = {
      {"version", "print the versions of fedec and the libraries it was built with",
       RunVersion},
  };
  return kCommands;
}

}  // namespace fedec::tools
