// `fedec nav adapt --fleet DIR --models DIR --robot ID [--update round|local] [--seed S]
//  [--distance-m D] [--max-trial-s S] [--epochs E] [--repeat R] [--control BOOL]
//  [--update-without-hit BOOL] [--learning-rate LR] [--batch B] [--codec C] [--eps E]
//  [--min-pts K] [--embedder SPEC] [--work-dir DIR] [--predict-every K] [--threads T]
//  [--json OUT] [--png-dir DIR]`: the paper's adaptation scenario (tools/nav/adaptation.h).
// In a forest world (--seed) a corridor from the start to a goal D m east is cleared and
// one low branch is laid across it halfway; robot ID of the fleet (--fleet, a `fedec synth`
// folder) drives with the model it holds (--models DIR/ID.blob, e.g. an experiment's
// OUT/models/fedec). If run 1 hit the branch (or --update-without-hit), the run's frames
// are labelled and join its training split (fedec-robot's split), R times; then the update:
//   round  one Fed-EC round of the whole fleet (tools/nav/cluster_round.h): every robot
//          trains E epochs from its model in DIR on its own data (ID on its data plus the
//          run), uploads to a server::Federation in process, which clusters the robots'
//          embeddings and averages within each cluster; ID installs its cluster's model;
//   local  ID's own E epochs alone (no peers, no server);
// and it drives again from the same start. With --control (the default) the same update
// is made a second time from the same starting model without the run's frames (R = 0),
// and run 2 driven with that model too: what any further training does, the run's data
// apart. Prints and writes run 1's outcome, each condition's run 2 outcome, whether each
// hit the branch, the model's mu_hat on the branch's pixels over run 1's frames before
// and after each update, the rounds' clusters, and a PNG of each path.
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/embed/embedder.h"
#include "common/nn/parallel.h"
#include "tools/sim/environment.h"
#include "tools/sim/rng.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_file.h"
#include "tools/nav/adaptation.h"
#include "tools/nav/cluster_round.h"
#include "tools/nav/trial_png.h"
#include "tools/experiment/fleet_manifest.h"
#include "tools/experiment/robot_data.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

constexpr robot::nav::GeodeticPoint kDatum{40.1106, -88.2073, 220.0};

struct AdaptFlags {
  std::string fleet, models, robot, update = "round", json_path, png_dir;
  std::string codec = "int8", eps = "auto", embedder = "imagestats", work_dir;
  int64_t seed = 1;
  double distance_m = 12;
  double max_trial_s = 60;
  int epochs = 2, repeat = 4, batch = 16, predict_every = 3, threads = 2, min_pts = 2;
  double learning_rate = 1e-3;
  bool control = true, update_without_hit = false;
};

nlohmann::json RunJson(const nav::TrialResult& r, bool hit_branch, const std::string& png) {
  return {{"outcome", nav::TrialOutcomeName(r.outcome)},
          {"hit_branch", hit_branch},
          {"time_s", r.time_s},
          {"path_m", r.path_m},
          {"png", png}};
}

nlohmann::json PredictionJson(const nav::ObstaclePrediction& p) {
  return {{"frames", p.frames()},
          {"frames_with_pixels", p.frames_with_pixels()},
          {"pixels", p.pixels()},
          {"mean_mu_hat", p.mean_mu_hat()},  // NaN (null) without pixels.
          {"share_below_obstacle_mu", p.share_below_obstacle_mu()}};
}

nlohmann::json BranchJson(const nav::BranchPrediction& b) {
  return {{"all", PredictionJson(b.all)},
          {"labelled", PredictionJson(b.labelled)},
          {"held_out", PredictionJson(b.held_out)}};
}

std::string BranchLine(const nav::BranchPrediction& b) {
  return fmt::format(
      "branch mu_hat over run 1's {} frames: {:.3f} on {} pixels ({:.1f} % < 0.15); on the "
      "{} labelled ones {:.3f} ({:.1f} % < 0.15); held-out views (+-0.5 m): {:.3f} on {} pixels "
      "({:.1f} % < 0.15)",
      b.all.frames(), b.all.mean_mu_hat(), b.all.pixels(), 100 * b.all.share_below_obstacle_mu(),
      b.labelled.pixels(), b.labelled.mean_mu_hat(), 100 * b.labelled.share_below_obstacle_mu(),
      b.held_out.mean_mu_hat(), b.held_out.pixels(), 100 * b.held_out.share_below_obstacle_mu());
}

// The fleet's robots that train from the start, with their splits and embeddings.
struct FleetData {
  std::vector<experiment::RobotData> robots;
  size_t self = 0;  // Index of --robot.
};

StatusOr<FleetData> LoadFleetData(const AdaptFlags& flags) {
  ASSIGN_OR_RETURN(experiment::FleetManifest manifest, experiment::ReadFleetManifest(flags.fleet));
  ASSIGN_OR_RETURN(std::unique_ptr<embed::Embedder> embedder, embed::MakeEmbedder(flags.embedder));
  FleetData fleet;
  bool found = false;
  for (const experiment::FleetMember& member : manifest.robots) {
    if (member.joins_later) continue;
    if (member.id == flags.robot) fleet.self = fleet.robots.size(), found = true;
    ASSIGN_OR_RETURN(experiment::RobotData r,
                     experiment::LoadRobotData(manifest, member, *embedder, {}));
    fleet.robots.push_back(std::move(r));
  }
  if (!found) {
    return NotFoundError(fmt::format("robot {} is not a robot of the fleet {} that trains",
                                     flags.robot, flags.fleet));
  }
  return fleet;
}

std::string ModelPath(const AdaptFlags& flags, const std::string& robot) {
  return flags.models + "/" + robot + ".blob";
}

models::TrainOptions TrainOptionsOf(const AdaptFlags& flags) {
  models::TrainOptions train;
  train.epochs = flags.epochs;
  train.batch_size = flags.batch;
  train.learning_rate = static_cast<float>(flags.learning_rate);
  train.validation_fraction = 0;
  train.seed = static_cast<uint64_t>(flags.seed);
  return train;
}

// The Fed-EC round as the update; what it did goes to *log.
nav::ModelUpdate RoundUpdate(const AdaptFlags& flags, const FleetData& fleet, nlohmann::json* log) {
  return [&flags, &fleet, log](const data::SampleSource& with_run,
                               robot::nav::NavModel* model) -> StatusOr<double> {
    std::vector<nav::RoundMember> members;
    for (size_t i = 0; i < fleet.robots.size(); ++i) {
      const experiment::RobotData& r = fleet.robots[i];
      nav::RoundMember m{r.member.id, r.train.get(), r.embedding, {}};
      if (i == fleet.self) {
        m.data = &with_run;
        m.model = model->model->ToModelState();
      } else {
        ASSIGN_OR_RETURN(m.model, proto::ReadBlobFile(ModelPath(flags, r.member.id)));
      }
      members.push_back(std::move(m));
    }
    nav::ClusterRoundOptions options;
    options.train = TrainOptionsOf(flags);
    options.codec.codec = flags.codec;
    options.eps = flags.eps;
    options.min_pts = flags.min_pts;
    options.state_dir = flags.work_dir;
    options.progress = [](const std::string& line) {
      std::printf("round: %s\n", line.c_str());
      std::fflush(stdout);
    };
    std::error_code ignored;
    std::filesystem::remove_all(options.state_dir, ignored);
    StatusOr<nav::ClusterRoundResult> round =
        nav::RunClusterRound(model->preset, options, &members);
    std::filesystem::remove_all(options.state_dir, ignored);
    if (!round.ok()) return round.status();
    const int cluster = round->clusters[fleet.self];
    nlohmann::json per_robot = nlohmann::json::array();
    for (size_t i = 0; i < members.size(); ++i) {
      per_robot.push_back({{"robot", members[i].id},
                           {"environment", fleet.robots[i].member.environment},
                           {"samples", members[i].data->size()},
                           {"cluster", round->clusters[i]},
                           {"train_loss", round->train_loss[i]},
                           {"upload_bytes", round->upload_bytes[i]}});
      std::printf("round: %s (%s) -> cluster %d%s\n", members[i].id.c_str(),
                  fleet.robots[i].member.environment.c_str(), round->clusters[i],
                  round->clusters[i] == cluster && i != fleet.self ? ", a peer" : "");
    }
    *log = {{"seconds", round->seconds}, {"cluster", cluster}, {"robots", per_robot}};
    RETURN_IF_ERROR(model->model->LoadModelState(members[fleet.self].model));
    return round->train_loss[fleet.self];
  };
}

// The update conditions: the run's frames R times, and with --control the same without.
std::vector<nav::UpdateCondition> ConditionsOf(const AdaptFlags& flags, const FleetData& fleet,
                                               std::vector<nlohmann::json>* round_logs) {
  std::vector<int> repeats = {flags.repeat};
  if (flags.control && flags.repeat != 0) repeats.push_back(0);
  round_logs->resize(repeats.size());
  std::vector<nav::UpdateCondition> conditions;
  for (size_t i = 0; i < repeats.size(); ++i) {
    nav::UpdateCondition c;
    c.name = flags.update + (repeats[i] == 0 ? "_norun" : "");
    c.repeat_run = repeats[i];
    c.update = flags.update == "round" ? RoundUpdate(flags, fleet, &(*round_logs)[i])
                                       : nav::LocalUpdate(TrainOptionsOf(flags));
    conditions.push_back(std::move(c));
  }
  return conditions;
}

// Prints each run and writes its PNG; returns the conditions' JSON.
StatusOr<nlohmann::json> Report(const AdaptFlags& flags, const sim::World& world,
                                const nav::TrialSpec& spec, const nav::NavTrialOptions& options,
                                const nav::AdaptationReport& r,
                                const std::vector<nlohmann::json>& round_logs,
                                std::string* run1_png) {
  auto png = [&](const std::string& name, const nav::TrialResult& run) -> StatusOr<std::string> {
    if (flags.png_dir.empty()) return std::string();
    const std::string path = fmt::format("{}/nav_adapt_{}.png", flags.png_dir, name);
    RETURN_IF_ERROR(nav::WritePng(path, nav::DrawTrial(world, spec.start, run, options.reached_m)));
    return path;
  };
  auto print = [](const std::string& what, const nav::TrialResult& run, bool hit) {
    std::printf("%s: %s after %.1f s, %.1f m driven%s\n", what.c_str(),
                nav::TrialOutcomeName(run.outcome), run.time_s, run.path_m,
                hit ? ", hit the low branch" : "");
  };
  print("run 1", r.before, r.before_hit_branch);
  std::printf("before any update, %s\n", BranchLine(r.branch_before).c_str());
  ASSIGN_OR_RETURN(*run1_png, png("run1", r.before));
  if (!r.before_hit_branch && r.conditions.empty()) {
    std::printf("run 1 did not hit the branch: not an adaptation case, no update made\n");
  }
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < r.conditions.size(); ++i) {
    const nav::ConditionReport& c = r.conditions[i];
    std::printf("after %s (run x %d, %d samples): %s\n", c.name.c_str(), c.repeat_run,
                c.update_samples, BranchLine(c.branch).c_str());
    print("run 2 after " + c.name, c.after, c.after_hit_branch);
    ASSIGN_OR_RETURN(std::string path, png(c.name + "_run2", c.after));
    out.push_back({{"name", c.name},
                   {"repeat_run", c.repeat_run},
                   {"update_samples", c.update_samples},
                   {"train_loss", c.train_loss},
                   {"round", i < round_logs.size() ? round_logs[i] : nlohmann::json()},
                   {"branch", BranchJson(c.branch)},
                   {"after", RunJson(c.after, c.after_hit_branch, path)}});
  }
  return out;
}

StatusOr<nlohmann::json> Adapt(const AdaptFlags& flags) {
  sim::Rng rng(static_cast<uint64_t>(flags.seed));
  std::unique_ptr<sim::World> world = sim::BuildWorld(sim::Environment::kForest, rng);
  nav::NavTrialOptions options;
  options.predict_every_steps = flags.predict_every;
  ASSIGN_OR_RETURN(robot::nav::LocalFrame frame, robot::nav::LocalFrame::Create(kDatum));
  nav::TrialSpec spec;
  spec.start = {static_cast<float>(-flags.distance_m / 2), 0, 0};
  spec.goal = frame.ToGeodetic({flags.distance_m / 2, 0, 0});
  spec.datum = kDatum;
  spec.timeout_s = flags.max_trial_s;
  const int branch =
      nav::PlaceLowBranch(spec.start, {flags.distance_m / 2, 0}, nav::BranchScene{}, world.get());
  ASSIGN_OR_RETURN(FleetData fleet, LoadFleetData(flags));
  const std::string model_path = ModelPath(flags, flags.robot);
  ASSIGN_OR_RETURN(robot::nav::NavModel model, robot::nav::LoadNavModel(model_path));
  if (model.preset.kind != models::ModelKind::kWayfast) {
    return InvalidArgumentError("fedec nav adapt: " + model_path + " is a " + model.preset.name +
                                " model; the scenario needs a WayFAST one");
  }
  nav::AdaptationOptions adaptation;
  adaptation.update_without_hit = flags.update_without_hit;
  std::vector<nlohmann::json> round_logs;
  adaptation.conditions = ConditionsOf(flags, fleet, &round_logs);
  std::printf("run 1 with %s (%s) ...\n", model_path.c_str(), model.preset.name.c_str());
  std::fflush(stdout);
  const experiment::RobotData& self = fleet.robots[fleet.self];
  ASSIGN_OR_RETURN(nav::AdaptationReport r,
                   nav::RunAdaptation(*world, branch, spec, options, *self.train, adaptation,
                                      &model, static_cast<uint64_t>(flags.seed)));
  std::string run1_png;
  ASSIGN_OR_RETURN(nlohmann::json conditions,
                   Report(flags, *world, spec, options, r, round_logs, &run1_png));
  return nlohmann::json{{"model", model_path},
                        {"robot", flags.robot},
                        {"fleet", flags.fleet},
                        {"update", flags.update},
                        {"seed", flags.seed},
                        {"distance_m", flags.distance_m},
                        {"epochs", flags.epochs},
                        {"run_samples", r.run_samples},
                        {"dataset_samples", r.dataset_samples},
                        {"adaptation_case", r.before_hit_branch},
                        {"before", RunJson(r.before, r.before_hit_branch, run1_png)},
                        {"branch_before", BranchJson(r.branch_before)},
                        {"conditions", conditions}};
}

void RegisterAdaptFlags(base::ConfigSchema& schema, AdaptFlags& flags) {
  schema.String("fleet", &flags.fleet, "the fleet folder (`fedec synth`, holds fleet.json)");
  schema.String("models", &flags.models,
                "folder of the models the robots hold, one ID.blob each (e.g. an experiment's "
                "OUT/models/fedec)");
  schema.String("robot", &flags.robot, "the robot that drives (a forest robot of the fleet)");
  schema.Choice("update", &flags.update, {"round", "local"},
                "round: a Fed-EC round of the fleet updates the robot's cluster model; local: "
                "the robot's own training alone");
  schema.Int("seed", &flags.seed, 0, 1'000'000'000, "seed of the forest world and the runs");
  schema.Double("distance_m", &flags.distance_m, 4, 40, "start-to-goal distance, east");
  schema.Double("max_trial_s", &flags.max_trial_s, 5, 600, "time limit of each run");
  schema.Int("epochs", &flags.epochs, 1, 100, "epochs of the update");
  schema.Int("repeat", &flags.repeat, 0, 100,
             "times the run's frames appear in the update (0: not at all)");
  schema.Bool("control", &flags.control,
              "also make the same update from the same starting model without the run's "
              "frames, and drive run 2 with it (--control=false: not)");
  schema.Bool("update_without_hit", &flags.update_without_hit,
              "make the updates even when run 1 did not hit the branch (not an adaptation "
              "case)");
  schema.Int("batch", &flags.batch, 1, 1024, "batch size of the update");
  schema.Double("learning_rate", &flags.learning_rate, 1e-8, 1, "Adam learning rate");
  schema.Int("predict_every", &flags.predict_every, 1, 100, "render and predict every K steps");
  schema.Int("threads", &flags.threads, 1, 256, "worker threads of the model");
  schema.String("codec", &flags.codec, "the robots' update codec in the round (fp32|fp16|int8)");
  schema.String("eps", &flags.eps, "the server's DBSCAN eps: a number or auto");
  schema.Int("min_pts", &flags.min_pts, 1, 1000, "the server's DBSCAN minPts");
  schema.String("embedder", &flags.embedder, "embedder spec: imagestats | onnx:PATH");
  schema.String("work_dir", &flags.work_dir,
                "the round's server state, removed after it (default: --json's folder/adapt_work)");
  schema.String("json", &flags.json_path, "write the results as JSON to this file");
  schema.String("png_dir", &flags.png_dir, "write every run's PNG here (default: --json's folder)");
}

// The flags, checked, with the folders that default to --json's; *exit for --help.
StatusOr<AdaptFlags> ParseAdaptFlags(int argc, char** argv, bool* exit, int* exit_code) {
  AdaptFlags flags;
  base::ConfigSchema schema("fedec nav adapt",
                            "The adaptation scenario: a run into a low branch, its data added "
                            "to the robot's dataset, a model update, and the next run.",
                            /*with_config_file=*/false);
  RegisterAdaptFlags(schema, flags);
  ASSIGN_OR_RETURN(base::CommandLine cl, schema.Parse(argc, argv));
  *exit = cl.exit;
  *exit_code = cl.exit_code;
  if (cl.exit) return flags;
  if (flags.fleet.empty() || flags.models.empty() || flags.robot.empty()) {
    return InvalidArgumentError("--fleet DIR, --models DIR and --robot ID are required");
  }
  if (flags.png_dir.empty() && !flags.json_path.empty()) {
    std::filesystem::path dir = std::filesystem::path(flags.json_path).parent_path();
    flags.png_dir = dir.empty() ? "." : dir.string();
  }
  if (flags.work_dir.empty()) {
    std::filesystem::path dir = std::filesystem::path(flags.json_path).parent_path();
    flags.work_dir = (dir.empty() ? std::filesystem::path(".") : dir).string() + "/adapt_work";
  }
  return flags;
}

}  // namespace

int RunNavAdapt(int argc, char** argv) {
  bool exit = false;
  int exit_code = 0;
  StatusOr<AdaptFlags> flags = ParseAdaptFlags(argc, argv, &exit, &exit_code);
  if (!flags.ok()) {
    return std::fprintf(stderr, "fedec nav adapt: %s\n", flags.status().ToString().c_str()), 2;
  }
  if (exit) return exit_code;
  nn::SetNumThreads(flags->threads);
  StatusOr<nlohmann::json> out = Adapt(*flags);
  if (!out.ok()) {
    return std::fprintf(stderr, "fedec nav adapt: %s\n", out.status().ToString().c_str()), 1;
  }
  if (!flags->json_path.empty()) {
    Status s = base::WriteFileAtomically(flags->json_path, out->dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec nav adapt: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
