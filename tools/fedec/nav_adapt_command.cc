// `fedec nav adapt --model FILE --data DIR [--seed S] [--distance-m D] [--max-trial-s S]
//  [--epochs E] [--repeat R] [--learning-rate LR] [--batch B] [--predict-every K]
//  [--threads T] [--json OUT] [--png-dir DIR]`: the paper's adaptation scenario
// (robot/nav/adaptation.h). In a forest world (--seed) a corridor from the start to a goal
// D m east is cleared and one low branch is laid across it halfway; the robot drives with
// its WayFAST model (--model, e.g. its Fed-EC cluster model), the run's frames are labelled
// and join its dataset (--data, a WayFAST-format folder), its model trains E epochs on
// both, and it drives again from the same start. Prints and writes both runs' outcomes,
// whether each hit the branch, and a PNG of each path.
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/data/dataset.h"
#include "common/nn/parallel.h"
#include "common/sim/environment.h"
#include "common/sim/rng.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "robot/nav/adaptation.h"
#include "robot/nav/trial_png.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

namespace nav = robot::nav;

constexpr nav::GeodeticPoint kDatum{40.1106, -88.2073, 220.0};

struct AdaptFlags {
  std::string model, data, json_path, png_dir;
  int64_t seed = 1;
  double distance_m = 12;
  double max_trial_s = 60;
  int epochs = 2, repeat = 4, batch = 16, predict_every = 3, threads = 2;
  double learning_rate = 1e-3;
};

nlohmann::json RunJson(const nav::TrialResult& r, bool hit_branch, const std::string& png) {
  return {{"outcome", nav::TrialOutcomeName(r.outcome)},
          {"hit_branch", hit_branch},
          {"time_s", r.time_s},
          {"path_m", r.path_m},
          {"png", png}};
}

StatusOr<nlohmann::json> Adapt(const AdaptFlags& flags) {
  sim::Rng rng(static_cast<uint64_t>(flags.seed));
  std::unique_ptr<sim::World> world = sim::BuildWorld(sim::Environment::kForest, rng);
  nav::NavTrialOptions options;
  options.predict_every_steps = flags.predict_every;
  ASSIGN_OR_RETURN(nav::LocalFrame frame, nav::LocalFrame::Create(kDatum));
  nav::TrialSpec spec;
  spec.start = {static_cast<float>(-flags.distance_m / 2), 0, 0};
  spec.goal = frame.ToGeodetic({flags.distance_m / 2, 0, 0});
  spec.datum = kDatum;
  spec.timeout_s = flags.max_trial_s;
  const int branch =
      nav::PlaceLowBranch(spec.start, {flags.distance_m / 2, 0}, nav::BranchScene{}, world.get());
  ASSIGN_OR_RETURN(nav::NavModel model, nav::LoadNavModel(flags.model));
  if (model.preset.kind != models::ModelKind::kWayfast) {
    return InvalidArgumentError("fedec nav adapt: " + flags.model + " is a " + model.preset.name +
                                " model; the scenario needs a WayFAST one");
  }
  ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> dataset, data::Dataset::Open(flags.data));
  nav::AdaptationOptions adaptation;
  adaptation.repeat_run = flags.repeat;
  adaptation.train.epochs = flags.epochs;
  adaptation.train.batch_size = flags.batch;
  adaptation.train.learning_rate = static_cast<float>(flags.learning_rate);
  adaptation.train.validation_fraction = 0;
  adaptation.train.seed = static_cast<uint64_t>(flags.seed);
  adaptation.train.progress = [](const std::string& line) {
    std::printf("update: %s\n", line.c_str());
    std::fflush(stdout);
  };
  std::printf("run 1 with %s (%s) ...\n", flags.model.c_str(), model.preset.name.c_str());
  std::fflush(stdout);
  ASSIGN_OR_RETURN(nav::AdaptationReport r,
                   nav::RunAdaptation(*world, branch, spec, options, *dataset, adaptation, &model,
                                      static_cast<uint64_t>(flags.seed)));
  std::string png[2];
  const nav::TrialResult* runs[2] = {&r.before, &r.after};
  for (int i = 0; i < 2 && !flags.png_dir.empty(); ++i) {
    png[i] = fmt::format("{}/nav_adapt_run{}.png", flags.png_dir, i + 1);
    RETURN_IF_ERROR(
        nav::WritePng(png[i], nav::DrawTrial(*world, spec.start, *runs[i], options.reached_m)));
  }
  for (int i = 0; i < 2; ++i) {
    std::printf("run %d: %s after %.1f s, %.1f m driven%s\n", i + 1,
                nav::TrialOutcomeName(runs[i]->outcome), runs[i]->time_s, runs[i]->path_m,
                (i == 0 ? r.before_hit_branch : r.after_hit_branch) ? ", hit the low branch" : "");
  }
  return nlohmann::json{{"model", flags.model},
                        {"data", flags.data},
                        {"seed", flags.seed},
                        {"distance_m", flags.distance_m},
                        {"run_samples", r.run_samples},
                        {"dataset_samples", r.dataset_samples},
                        {"repeat_run", flags.repeat},
                        {"epochs", flags.epochs},
                        {"train_loss", r.train_loss},
                        {"before", RunJson(r.before, r.before_hit_branch, png[0])},
                        {"after", RunJson(r.after, r.after_hit_branch, png[1])}};
}

}  // namespace

int RunNavAdapt(int argc, char** argv) {
  AdaptFlags flags;
  base::ConfigSchema schema("fedec nav adapt",
                            "The adaptation scenario: a run into a low branch, its data added "
                            "to the robot's dataset, a model update, and the next run.",
                            /*with_config_file=*/false);
  schema.String("model", &flags.model, "the robot's WayFAST model (a weight blob)");
  schema.String("data", &flags.data, "the robot's dataset folder (WayFAST format)");
  schema.Int("seed", &flags.seed, 0, 1'000'000'000, "seed of the forest world and the runs");
  schema.Double("distance_m", &flags.distance_m, 4, 40, "start-to-goal distance, east");
  schema.Double("max_trial_s", &flags.max_trial_s, 5, 600, "time limit of each run");
  schema.Int("epochs", &flags.epochs, 1, 100, "epochs of the update");
  schema.Int("repeat", &flags.repeat, 1, 100, "times the run's frames appear in the update");
  schema.Int("batch", &flags.batch, 1, 1024, "batch size of the update");
  schema.Double("learning_rate", &flags.learning_rate, 1e-8, 1, "Adam learning rate");
  schema.Int("predict_every", &flags.predict_every, 1, 100, "render and predict every K steps");
  schema.Int("threads", &flags.threads, 1, 256, "worker threads of the model");
  schema.String("json", &flags.json_path, "write the results as JSON to this file");
  schema.String("png_dir", &flags.png_dir, "write both runs' PNGs here (default: --json's folder)");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  if (flags.model.empty() || flags.data.empty()) {
    std::fprintf(stderr, "fedec nav adapt: --model FILE and --data DIR are required\n");
    return 2;
  }
  nn::SetNumThreads(flags.threads);
  if (flags.png_dir.empty() && !flags.json_path.empty()) {
    std::filesystem::path dir = std::filesystem::path(flags.json_path).parent_path();
    flags.png_dir = dir.empty() ? "." : dir.string();
  }
  StatusOr<nlohmann::json> out = Adapt(flags);
  if (!out.ok()) {
    return std::fprintf(stderr, "fedec nav adapt: %s\n", out.status().ToString().c_str()), 1;
  }
  if (!flags.json_path.empty()) {
    Status s = base::WriteFileAtomically(flags.json_path, out->dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec nav adapt: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
