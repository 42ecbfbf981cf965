// RunExperiment's sweeps: local epochs E against the rounds to a target loss (the
// paper's Fig. 3), and Fed-EC with each update codec (its bytes and its loss).
#include <algorithm>

#include "fmt/format.h"
#include "tools/experiment/experiment_internal.h"

namespace fedec::experiment {
namespace {

CodecOutcome FromRun(const std::string& codec, const ModeOutcome& m) {
  CodecOutcome c;
  c.codec = codec;
  c.average_by_round = m.AverageByRound();
  c.final_average_loss = m.AverageFinalLoss();
  c.upload_bytes = m.upload_bytes;
  c.seconds = m.seconds;
  const size_t robots = m.upload_bytes.size(), rounds = m.val_loss.size();
  uint64_t first = 0, later = 0;
  for (size_t i = 0; i < robots; ++i) {
    first += m.first_round_bytes[i];
    later += m.upload_bytes[i] - m.first_round_bytes[i];
  }
  c.first_round_bytes_per_robot = first / robots;
  // Rounds 2.. send deltas against the last cluster model: the steady-state cost.
  c.bytes_per_robot_per_round = rounds < 2 ? 0 : later / (robots * (rounds - 1));
  return c;
}

}  // namespace

Status RunEpochSweep(const Fleet& fleet, ExperimentResult* result) {
  const ExperimentOptions& o = result->options;
  const double central = result->central.AverageFinalLoss();
  if (o.target_loss) {
    result->target_loss = *o.target_loss;
    result->target_rule = "given with --target-loss";
  } else {
    result->target_loss = kTargetOverCentral * central;
    result->target_rule = fmt::format("{:.2f} x Central's final average validation loss ({:.5f})",
                                      kTargetOverCentral, central);
  }
  const int rounds = o.sweep_rounds > 0 ? o.sweep_rounds : o.rounds;
  for (int e : o.sweep_epochs) {
    SweepPoint p;
    p.local_epochs = e;
    if (e == o.local_epochs && rounds == o.rounds) {
      p.average_by_round = result->fedec.AverageByRound();  // The main Fed-EC run.
      p.seconds = result->fedec.seconds;
    } else {
      FlRun run{"sweep-fedec", false, e, rounds, o.codec, false, result->target_loss};
      ASSIGN_OR_RETURN(FederatedResult fl, RunFlMode(fleet, o, run));
      p.average_by_round = FromFederated("fedec", fl, e).AverageByRound();
      p.seconds = fl.seconds;
    }
    p.rounds_to_target = RoundsToTarget(p.average_by_round, result->target_loss);
    result->sweep.push_back(std::move(p));
  }
  return OkStatus();
}

Status RunCodecSweep(const Fleet& fleet, ExperimentResult* result) {
  const ExperimentOptions& o = result->options;
  for (const std::string& codec : o.sweep_codecs) {
    if (codec == o.codec) {  // The main Fed-EC run.
      result->codecs.push_back(FromRun(codec, result->fedec));
      continue;
    }
    FlRun run{"codec-fedec", false, o.local_epochs, o.rounds, codec, false, std::nullopt};
    ASSIGN_OR_RETURN(FederatedResult fl, RunFlMode(fleet, o, run));
    result->codecs.push_back(FromRun(codec, FromFederated("fedec", fl, o.local_epochs)));
  }
  return OkStatus();
}

}  // namespace fedec::experiment
