// `fedec experiment --data DIR --model PRESET --rounds N --local-epochs E --out DIR
//  [--json PATH] [--transport inproc|tcp] [--seed S] ...`: Local / Central / FedAvg /
// Fed-EC side by side on one fleet folder, and the report (tools/experiment/).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/log.h"
#include "common/nn/parallel.h"
#include "fmt/format.h"
#include "robot/update_encoder.h"
#include "tools/experiment/experiment.h"
#include "tools/experiment/report.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

struct ExperimentFlags {
  experiment::ExperimentOptions o;
  int64_t seed = 1;
  int threads = 2;
  double target_loss = 0;
  std::string sweep_epochs = "1,2,5,10";
  std::string sweep_codecs = "fp32,fp16,int8,topk";
  std::string extra_modes;
  std::string score_loss_weights;
  bool clustering_only = false;
  std::string json_path;
};

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

// --score-loss-weights: comma-separated weights >= 0; false (after saying why) otherwise.
bool ParseWeights(const std::string& text, std::vector<float>* out) {
  for (const std::string& w : SplitList(text)) {
    char* end = nullptr;
    const float value = std::strtof(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || !std::isfinite(value) || value < 0) {
      std::fprintf(stderr, "fedec experiment: --score-loss-weights: '%s' is not a weight >= 0\n",
                   w.c_str());
      return false;
    }
    out->push_back(value);
  }
  return true;
}

// What is compared: the budget, the extra methods, the eps rules, the score's weighting.
void RegisterComparisons(base::ConfigSchema& s, ExperimentFlags& f) {
  experiment::ExperimentOptions& o = f.o;
  s.Choice("budget", &o.budget, {"custom", "paper"},
           "paper: the paper's budget (every sample, 30 rounds, E = 5, Local and Central 30 "
           "epochs, batch 16, Adam lr 1e-4), overriding --rounds, --local-epochs, "
           "--data-fraction, --batch and --learning-rate; custom: those flags as given");
  s.String("extra_modes", &f.extra_modes,
           "clustered-FL methods to run beside the four modes with the same budget: "
           "'ifca', 'cfl' or 'ifca,cfl' ('' = none)");
  s.Int("ifca_models", &o.ifca_models, 1, 64, "IFCA: k, the cluster models sent to every robot");
  s.Int("cfl_warmup_rounds", &o.cfl_warmup_rounds, 0, 10000,
        "CFL: rounds before a cluster may split");
  s.Double("cfl_split_ratio", &o.cfl_split_ratio, 1e-6, 1,
           "CFL: a cluster splits when |mean update| < ratio x max |update|");
  s.String("score_loss_weights", &f.score_loss_weights,
           "wayfast: the five mu-bin weights W0,...,W4 every mode is scored with ('' = over "
           "the union of the training robots' training splits; give another run's "
           "score_loss_weights to score two fleets alike)");
  s.Double("hand_eps", &o.hand_eps, 0, 1e9,
           "hand-set eps compared with the auto, gap and silhouette rules in the report "
           "(0 = none)");
}

void Register(base::ConfigSchema& s, ExperimentFlags& f) {
  experiment::ExperimentOptions& o = f.o;
  RegisterComparisons(s, f);
  s.Bool("clustering_only", &f.clustering_only,
         "only embed the fleet and compare the eps rules (no training); writes --json");
  s.String("data", &o.data_dir, "fleet folder written by `fedec synth` (holds fleet.json)");
  s.Choice("model", &o.model, {"wayfast-lite", "badgr-lite", "wayfast", "badgr"},
           "model preset (the paper-scale wayfast and badgr are slow on a CPU)");
  s.Int("rounds", &o.rounds, 1, 10000,
        "FL rounds; Local and Central train as many epochs (the paper's budget)");
  s.Int("local_epochs", &o.local_epochs, 1, 1000, "E: local epochs per FL round");
  s.String("out", &o.out_dir, "output folder: report.md, PNG figures, experiment.json, models/");
  s.String("work_dir", &o.work_dir,
           "scratch folder for the servers' durable state, removed at the end (default "
           "OUT/work; a tmpfs such as /dev/shm/x spares the disk the fsyncs)");
  s.String("json", &f.json_path, "also write the results as JSON to this file");
  s.Bool("resume", &o.resume,
         "reuse the modes an earlier run into the same --out finished with the same options "
         "(OUT/checkpoints/; every finished mode is saved there either way)");
  s.Choice("transport", &o.transport, {"inproc", "tcp"},
           "inproc: the server's Federation in this process, robots simulated (fast); tcp: a "
           "fedec-server process and one fedec-robot daemon per robot on loopback");
  s.Int("seed", &f.seed, 0, INT64_MAX,
        "seed of the initial model every robot and mode starts from");
  s.Choice("codec", &o.codec, {"fp32", "fp16", "int8", "topk", "topk8"},
           "the robots' update codec in the FedAvg and Fed-EC runs");
  s.Double("topk_density", &o.topk_density, 1e-6, 1, "share of values kept by topk");
  s.Int("batch", &o.train.batch, 1, 4096, "training batch size");
  s.Double("learning_rate", &o.train.learning_rate, 1e-8, 1, "Adam learning rate");
  s.Double("data_fraction", &o.data_fraction, 1e-3, 1,
           "keep the first fraction of each robot's rows (quick runs; sizes stay unequal)");
  s.String("embedder", &o.embedder, "embedder spec: imagestats | onnx:PATH");
  s.String("eps", &o.eps, "the server's DBSCAN eps: a number, silhouette, gap or auto");
  s.Int("min_pts", &o.min_pts, 1, 1000, "the server's DBSCAN minPts");
  s.String("sweep_epochs", &f.sweep_epochs, "local epochs E of the Fig. 3 sweep ('' = none)");
  s.Int("sweep_rounds", &o.sweep_rounds, 0, 10000, "rounds of each sweep run (0 = --rounds)");
  s.String("sweep_codecs", &f.sweep_codecs,
           "codecs of the codec sweep, NAME or NAME@DENSITY for top-k ('' = none)");
  s.Double("target_loss", &f.target_loss, 0, 1e9,
           "target loss of the E sweep (0 = 1.1 x Central's final average loss)");
  s.String("server_binary", &o.server_binary,
           "tcp: the fedec-server binary (default: found beside this one)");
  s.String("robot_binary", &o.robot_binary,
           "tcp: the fedec-robot binary (default: found beside this one)");
  s.Double("upload_mbps", &o.upload_mbps, 0, 1e5, "tcp: the robots' uplink rate (0 = unlimited)");
  s.Int("threads", &f.threads, 1, 256, "training threads");
}

void ApplyPaperBudget(experiment::ExperimentOptions* o) {
  o->rounds = experiment::kPaperRounds;
  o->local_epochs = experiment::kPaperLocalEpochs;
  o->data_fraction = 1.0;
  o->train.batch = experiment::kPaperBatch;
  o->train.learning_rate = experiment::kPaperLearningRate;
}

// Parses into `f`; -1 to go on, or the exit code.
int Parse(int argc, char** argv, ExperimentFlags* f) {
  base::ConfigSchema schema(
      "fedec experiment",
      "Train Local, Central, FedAvg and Fed-EC on one fleet folder with the same model, "
      "splits and initial weights, each robot scored on its own validation split; FedAvg "
      "and Fed-EC run through the robots' update encoding and the server's Federation "
      "(--transport tcp: through fedec-server and one fedec-robot daemon per robot). "
      "Then: clusters vs environments (ARI, PCA picture), transfer to the joining robots, "
      "the local-epochs sweep, the codec sweep. Writes report.md, figures, experiment.json "
      "and every model (models/<mode>/<robot>.blob) into --out.",
      /*with_config_file=*/false);
  Register(schema, *f);
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  if (f->o.data_dir.empty() || f->o.out_dir.empty()) {
    std::fprintf(stderr, "fedec experiment: give --data DIR and --out DIR; see --help\n");
    return 2;
  }
  f->o.seed = static_cast<uint64_t>(f->seed);
  if (f->o.budget == "paper") ApplyPaperBudget(&f->o);
  for (const std::string& m : SplitList(f->extra_modes)) {
    if (m != "ifca" && m != "cfl") {
      std::fprintf(stderr, "fedec experiment: --extra-modes: '%s' is not ifca or cfl\n",
                   m.c_str());
      return 2;
    }
    f->o.extra_modes.push_back(m);
  }
  if (!ParseWeights(f->score_loss_weights, &f->o.score_loss_weights)) return 2;
  if (f->target_loss > 0) f->o.target_loss = f->target_loss;
  f->o.sweep_codecs = SplitList(f->sweep_codecs);
  f->o.sweep_epochs.clear();
  for (const std::string& e : SplitList(f->sweep_epochs)) {
    const int epochs = std::atoi(e.c_str());
    if (epochs < 1) {
      std::fprintf(stderr, "fedec experiment: --sweep-epochs: '%s' is not a positive integer\n",
                   e.c_str());
      return 2;
    }
    f->o.sweep_epochs.push_back(epochs);
  }
  for (const std::string& c : f->o.sweep_codecs) {
    StatusOr<robot::UpdateCodecOptions> codec = robot::ParseUpdateCodec(c, f->o.topk_density);
    if (!codec.ok()) {
      std::fprintf(stderr, "fedec experiment: --sweep-codecs: %s\n",
                   std::string(codec.status().message()).c_str());
      return 2;
    }
  }
  return -1;
}

// What placed a joining robot: the join radius applies only beyond eps
// (server::DecideJoin), so a radius is printed only where it decided.
std::string JoinPlacement(const experiment::TransferOutcome& t) {
  if (t.within_eps) return "within eps";
  if (t.cluster >= 0) return fmt::format("within the join radius {:.4f}", t.join_radius);
  if (t.join_radius > 0) return fmt::format("beyond the join radius {:.4f}", t.join_radius);
  return "noise, no join radius applies";
}

void PrintEpsRules(const experiment::ExperimentResult& r) {
  for (const experiment::EpsRuleOutcome& e : r.eps_rules) {
    std::printf("eps %-4s %.4f: %d clusters, %d noise robots, ARI %.3f\n", e.rule.c_str(), e.eps,
                e.clusters, e.noise_robots, e.ari);
  }
}

// The training robots' mean embeddings and environments, so that an eps rule can be
// tried on a fleet without rendering and embedding it again.
nlohmann::json RobotEmbeddingsJson(const experiment::ExperimentResult& r) {
  nlohmann::json robots = nlohmann::json::array();
  for (const experiment::RobotInfo& robot : r.robots) {
    robots.push_back({{"id", robot.id},
                      {"environment", robot.environment},
                      {"embedding", robot.embedding}});
  }
  return robots;
}

// --clustering-only: the eps rules on the fleet's embeddings.
int RunClusteringOnly(const ExperimentFlags& f) {
  StatusOr<experiment::ExperimentResult> result = experiment::RunClusteringReport(f.o);
  Status s = result.status();
  if (s.ok() && !f.json_path.empty()) {
    nlohmann::json j = {{"data", f.o.data_dir},
                        {"embedder", f.o.embedder},
                        {"min_pts", f.o.min_pts},
                        {"fleet_seed", result->fleet_seed ? nlohmann::json(*result->fleet_seed)
                                                          : nlohmann::json(nullptr)},
                        {"eps_rules", experiment::EpsRulesJson(*result)},
                        {"robots", RobotEmbeddingsJson(*result)}};
    s = base::WriteFileAtomically(f.json_path, j.dump(2) + "\n");
  }
  if (!s.ok()) {
    std::fprintf(stderr, "fedec experiment: %s\n", s.ToString().c_str());
    return 1;
  }
  PrintEpsRules(*result);
  return 0;
}

void PrintSummary(const experiment::ExperimentResult& r) {
  std::printf("\n%-8s %-13s %-8s %s\n", "mode", "avg_val_loss", "IPR_%", "epochs");
  auto row = [](const char* name, const experiment::ModeOutcome& m, const double* ipr) {
    std::printf("%-8s %-13.5f %-8s %d%s\n", name, m.AverageFinalLoss(),
                ipr ? fmt::format("{:.0f}", 100 * *ipr).c_str() : "-",
                ipr ? m.epochs_per_round : m.epochs_total, ipr ? " per round" : "");
  };
  row("Local", r.local, nullptr);
  row("Central", r.central, nullptr);
  row("FedAvg", r.fedavg, &r.fedavg_ipr);
  row("Fed-EC", r.fedec, &r.fedec_ipr);
  for (size_t k = 0; k < r.extra.size(); ++k) {
    row(r.extra[k].name == "ifca" ? "IFCA" : "CFL", r.extra[k], &r.extra_ipr[k]);
  }
  std::printf("untrained initial model: %.5f (every mode starts from it)\n", r.untrained_loss);
  std::printf("clusters vs environments: ARI %.3f\n", r.ari);
  PrintEpsRules(r);
  for (const auto& t : r.transfer) {
    const std::string placed_by = JoinPlacement(t);
    std::printf(
        "join %s (%s): cluster %s, loss %.5f (FedAvg model %.5f, own data only %.5f); nearest "
        "robot %.4f, nearest core point %.4f, eps %.4f: %s\n",
        t.id.c_str(), t.environment.c_str(),
        t.cluster < 0 ? "noise" : std::to_string(t.cluster).c_str(), t.cluster_model_loss,
        t.fedavg_model_loss, t.local_only_loss, t.nearest_distance, t.nearest_core_distance, t.eps,
        placed_by.c_str());
  }
  std::printf("report: %s/report.md (%.0f s)\n", r.options.out_dir.c_str(), r.seconds);
}

}  // namespace

int RunExperiment(int argc, char** argv) {
  ExperimentFlags f;
  if (const int rc = Parse(argc, argv, &f); rc >= 0) return rc;
  nn::SetNumThreads(f.threads);
  base::SetLogLevel(base::LogLevel::kWarning);  // The federation's per-upload lines.
  f.o.progress = [](const std::string& line) {
    std::fprintf(stderr, "fedec experiment: %s\n", line.c_str());
  };
  if (f.clustering_only) return RunClusteringOnly(f);
  StatusOr<experiment::ExperimentResult> result = experiment::RunExperiment(f.o);
  Status s = result.status();
  if (s.ok()) s = experiment::WriteReport(*result, f.json_path);
  if (!s.ok()) {
    std::fprintf(stderr, "fedec experiment: %s\n", s.ToString().c_str());
    return 1;
  }
  PrintSummary(*result);
  return 0;
}

}  // namespace fedec::tools
