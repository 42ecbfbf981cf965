// fedec: the command-line tool (dataset synthesis, embeddings, experiments, benchmarks,
// keys, status). `fedec --help` lists the subcommands; `fedec CMD --help` explains one.
#include <cstdio>
#include <cstring>
#include <string>

#include "tools/fedec/commands.h"

namespace {

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "fedec: Fed-EC federated learning for robot fleets on slow links.\n\n"
               "Usage: fedec COMMAND [FLAGS]    (fedec COMMAND --help for its flags)\n\n"
               "Commands:\n");
  for (const auto& command : fedec::tools::AllCommands()) {
    std::fprintf(out, "  %-16s %s\n", command.name, command.summary);
  }
  std::fprintf(out,
               "\nThe daemons are separate binaries: fedec-server --help, "
               "fedec-robot --help.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    PrintUsage(stdout);
    return argc < 2 ? 2 : 0;
  }
  // Two-word commands ("bench train") are matched before one-word ones.
  for (int words = 2; words >= 1; --words) {
    if (argc < 1 + words) continue;
    std::string name = argv[1];
    if (words == 2) name += std::string(" ") + argv[2];
    for (const auto& command : fedec::tools::AllCommands()) {
      if (name != command.name) continue;
      std::string program = std::string("fedec ") + name;
      argv[words] = program.data();
      return command.run(argc - words, argv + words);
    }
  }
  std::fprintf(stderr, "fedec: unknown command '%s'\n\n", argv[1]);
  PrintUsage(stderr);
  return 2;
}
