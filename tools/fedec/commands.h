// The table of `fedec` subcommands. A subcommand is a function taking the arguments
// after its name (argv[0] is "fedec <name>") and returning the process exit code:
// 0 success, 1 the work failed, 2 bad usage.
#ifndef FEDEC_TOOLS_FEDEC_COMMANDS_H_
#define FEDEC_TOOLS_FEDEC_COMMANDS_H_

#include <span>

namespace fedec::tools {

struct Command {
  const char* name;     // "synth", or "bench train" for a two-word command.
  const char* summary;  // One line for `fedec --help`.
  int (*run)(int argc, char** argv);
};

std::span<const Command> AllCommands();

int RunVersion(int argc, char** argv);
int RunSynth(int argc, char** argv);
int RunEmbed(int argc, char** argv);
int RunImport(int argc, char** argv);
int RunCompareLabels(int argc, char** argv);
int RunBenchDbscan(int argc, char** argv);
int RunBenchAggregate(int argc, char** argv);
int RunBenchFleet(int argc, char** argv);
int RunBlobInfo(int argc, char** argv);
int RunBlobConvert(int argc, char** argv);
int RunKeygen(int argc, char** argv);
int RunBenchCodecs(int argc, char** argv);
int RunBenchThrottle(int argc, char** argv);
int RunBenchUpload(int argc, char** argv);
int RunStatus(int argc, char** argv);
int RunBenchMpc(int argc, char** argv);
int RunBenchTrain(int argc, char** argv);
int RunNav(int argc, char** argv);
int RunNavAdapt(int argc, char** argv);
int RunNavCollisions(int argc, char** argv);
int RunExperiment(int argc, char** argv);

}  // namespace fedec::tools

#endif  // FEDEC_TOOLS_FEDEC_COMMANDS_H_
