#include "tools/fedec/commands.h"

namespace fedec::tools {

std::span<const Command> AllCommands() {
  static const Command kCommands[] = {
      {"version", "print the versions of fedec and the libraries it was built with",
       RunVersion},
      {"bench train", "time training steps of a model preset (median step, samples/s)",
       RunBenchTrain},
  };
  return kCommands;
}

}  // namespace fedec::tools
