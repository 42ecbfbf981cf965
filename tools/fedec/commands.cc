#include "tools/fedec/commands.h"

namespace fedec::tools {

// experiment_summary_command.cc. Declared here rather than in commands.h, which every
// *_command.cc includes, so that adding it rebuilt one file instead of all of them on a
// loaded 2-core machine (move it to commands.h with the next change there).
int RunExperimentSummary(int argc, char** argv);

std::span<const Command> AllCommands() {
  static const Command kCommands[] = {
      {"version", "print the versions of fedec and the libraries it was built with",
       RunVersion},
      {"synth", "render a synthetic robot fleet (WayFAST-format datasets + fleet.json)",
       RunSynth},
      {"embed", "print and write the mean embedding of a dataset folder", RunEmbed},
      {"import", "a robot's ROS 1 bags into a dataset with WayFAST's self-supervised labels",
       RunImport},
      {"compare-labels", "imported labels of a synthetic raw log against the simulator's",
       RunCompareLabels},
      {"bench dbscan", "time DBSCAN on N x D embeddings, against sklearn's labels",
       RunBenchDbscan},
      {"bench aggregate", "time the streaming weighted average of fp32 models (GB/s)",
       RunBenchAggregate},
      {"bench fleet", "N simulated robots against a real fedec-server: round time, RSS, CPU",
       RunBenchFleet},
      {"blob info", "print what a weight blob holds", RunBlobInfo},
      {"blob convert", "re-encode a weight blob with another codec", RunBlobConvert},
      {"keygen", "issue or revoke a robot's pre-shared key", RunKeygen},
      {"bench codecs", "bytes on the wire of a model update under each blob codec",
       RunBenchCodecs},
      {"bench throttle", "goodput of a throttled session over loopback (and kernel tbf)",
       RunBenchThrottle},
      {"bench upload", "raw data vs Fed-EC updates through the real upload path at R Mbit/s",
       RunBenchUpload},
      {"status", "show a live fedec-server's rounds, robots, clusters and bytes", RunStatus},
      {"bench mpc", "time the navigation MPC per control step (CHOLMOD vs dense LU)",
       RunBenchMpc},
      {"bench train", "time training steps of a model preset (median step, samples/s)",
       RunBenchTrain},
      {"nav", "closed-loop navigation trials to GPS goals in a synthetic world", RunNav},
      {"nav adapt", "the adaptation scenario: hit a low branch, learn from the run, avoid it",
       RunNavAdapt},
      {"nav collisions", "how well a BADGR model predicts collisions on held-out frames",
       RunNavCollisions},
      {"experiment", "Local / Central / FedAvg / Fed-EC side by side on a fleet, and the report",
       RunExperiment},
      {"experiment summary", "Table I over several experiment runs (seeds): mean +- std, band",
       RunExperimentSummary},
  };
  return kCommands;
}

}  // namespace fedec::tools
