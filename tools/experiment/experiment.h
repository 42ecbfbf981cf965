// Experiment: the paper's evaluation on one fleet folder (issue 7): Local, Central,
// FedAvg and Fed-EC side by side with the same architecture, splits and initial model,
// each robot scored on its own validation split; then the clustering against the
// environments, the transfer to the robots that join later, the effect of the local
// epochs E on the rounds to a target loss, and the cost and effect of each update codec.
// RunExperiment computes; report_writer.h writes the files.
//
// The epoch budget (the paper's, Sec. V): Local and Central train `rounds` epochs (one
// epoch per round), FedAvg and Fed-EC `local_epochs` epochs per round on every robot.
//
// Thread-safety: not thread-safe; one experiment per process at a time (the nn pool).
#ifndef FEDEC_TOOLS_EXPERIMENT_EXPERIMENT_H_
#define FEDEC_TOOLS_EXPERIMENT_EXPERIMENT_H_

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "tools/experiment/robot_training.h"

namespace fedec::experiment {

// The paper's budget (Sec. V, "Training Parameters"): every sample, 30 rounds, E = 5 local
// epochs per round for the FL modes, 30 epochs for Local and Central (one per round),
// batch 16; the optimizer is the WayFAST reference's (Adam, lr 1e-4, weight decay 1e-5:
// the paper states none), which is fedec-robot's default.
inline constexpr int kPaperRounds = 30;
inline constexpr int kPaperLocalEpochs = 5;
inline constexpr int kPaperBatch = 16;
inline constexpr double kPaperLearningRate = 1e-4;

struct ExperimentOptions {
  std::string budget = "custom";  // paper | custom (the sizes below as given).
  std::string data_dir;
  std::string model = "badgr-lite";
  std::string out_dir;
  std::string work_dir;  // Scratch server state (removed at the end); empty: out_dir/work.
  int rounds = 10;
  int local_epochs = 2;
  std::string transport = "inproc";  // inproc | tcp
  uint64_t seed = 1;                 // The initial model of every robot and mode.
  std::string codec = "int8";        // The robots' codec in the FedAvg / Fed-EC runs.
  double topk_density = 0.01;
  TrainSettings train;
  double data_fraction = 1.0;
  std::string embedder = "imagestats";
  std::string eps = "silhouette";  // The server's --eps (its default).
  int min_pts = 2;
  // The clustering report compares the server's eps rules (auto, gap, silhouette) with
  // this hand-set eps on the fleet's embeddings (0: no hand-set row).
  double hand_eps = 0.2;
  // WayFAST: the w_bin every mode is scored with; empty: computed over the union of the
  // training robots' training splits. Given, two experiments on fleets whose training
  // labels differ (simulator labels against imported ones) are scored alike.
  std::vector<float> score_loss_weights;
  // The clustered-FL methods Fed-EC competes with (clustered_fl_run.h), run after the
  // four modes with the same budget: any of "ifca", "cfl".
  std::vector<std::string> extra_modes;
  int ifca_models = 3;
  int cfl_warmup_rounds = 5;
  double cfl_split_ratio = 0.25;
  std::vector<int> sweep_epochs = {1, 2, 5, 10};                             // Empty: no E sweep.
  int sweep_rounds = 0;                                                      // 0: `rounds`.
  std::vector<std::string> sweep_codecs = {"fp32", "fp16", "int8", "topk"};  // Empty: none.
  std::optional<double> target_loss;  // Default: kTargetOverCentral x Central's loss.
  // tcp only: the daemons' binaries and the robots' uplink rate (0: unthrottled).
  std::string server_binary;
  std::string robot_binary;
  double upload_mbps = 12;
  // Reuse the modes an earlier run of the same options finished (mode_checkpoint.h).
  // Every finished mode is saved under out_dir/checkpoints/ either way.
  bool resume = false;
  std::function<void(const std::string&)> progress;
};

// The E sweep's default target: within 10 % of central learning's final average loss.
inline constexpr double kTargetOverCentral = 1.10;

// One training mode's outcome over the training robots (input order).
struct ModeOutcome {
  std::string name;  // local | central | fedavg | fedec | ifca | cfl
  int epochs_per_round = 1;
  int epochs_total = 0;
  std::vector<std::vector<double>> val_loss;  // [round][robot]
  std::vector<uint64_t> upload_bytes;         // Per robot, whole run.
  std::vector<uint64_t> download_bytes;       // FL modes: per robot, whole run (0 for tcp).
  std::vector<uint64_t> first_round_bytes;    // FL modes: per robot, round 1 (whole models).
  std::vector<int> clusters;                  // FL modes: last round's cluster id, -1 noise.
  double seconds = 0;

  const std::vector<double>& final_loss() const { return val_loss.back(); }
  double AverageFinalLoss() const;
  std::vector<double> AverageByRound() const;
};

struct RobotInfo {
  std::string id;
  std::string environment;
  int environment_index = 0;
  int64_t train_samples = 0;
  int64_t validation_samples = 0;
  uint64_t dataset_bytes = 0;
  std::vector<float> embedding;
};

struct TransferOutcome {
  std::string id;
  std::string environment;
  int cluster = -1;               // Fed-EC's JOIN answer, -1 = noise.
  double cluster_model_loss = 0;  // The model Fed-EC hands it (initial model if noise).
  double fedavg_model_loss = 0;   // The FedAvg global model.
  double local_only_loss = 0;     // Trained `rounds` epochs on its own training split.
  double initial_model_loss = 0;  // The untrained initial model.
  // Why JOIN placed it (server::DecideJoin on the training robots' embeddings with the
  // run's eps rule): its distances to the nearest robot and core point, eps, and the
  // join radius (half its nearest cluster's separation; 0 when it does not apply).
  double nearest_distance = 0;
  double nearest_core_distance = 0;
  double eps = 0;
  double join_radius = 0;
  bool within_eps = false;
};

struct SweepPoint {
  int local_epochs = 0;
  std::vector<double> average_by_round;
  std::optional<int> rounds_to_target;  // 1-based; nullopt: not reached.
  double seconds = 0;
};

struct CodecOutcome {
  std::string codec;
  double final_average_loss = 0;
  std::vector<double> average_by_round;
  uint64_t bytes_per_robot_per_round = 0;    // Mean over robots and rounds after the first.
  uint64_t first_round_bytes_per_robot = 0;  // Round 1 sends whole models.
  std::vector<uint64_t> upload_bytes;        // Per robot, whole run.
  double seconds = 0;
};

// One eps rule on the training robots' embeddings (server::ClusterRobots), against the
// environments.
struct EpsRuleOutcome {
  std::string rule;  // auto | gap | hand
  double eps = 0;
  double ari = 0;
  int clusters = 0;
  int noise_robots = 0;
};

struct ExperimentResult {
  ExperimentOptions options;
  std::string preset;
  int64_t parameters = 0;
  std::vector<std::string> environments;
  std::vector<RobotInfo> robots;   // Training robots.
  std::vector<RobotInfo> joiners;  // Robots that join later.
  ModeOutcome local, central, fedavg, fedec;
  double fedavg_ipr = 0, fedec_ipr = 0;
  // The extra modes that ran (options.extra_modes order) and their IPR.
  std::vector<ModeOutcome> extra;
  std::vector<double> extra_ipr;
  std::optional<int64_t> fleet_seed;  // fleet.json's seed.
  double untrained_loss = 0;          // The initial model's average validation loss.
  std::vector<float> score_loss_weights;  // Every mode's score (RobotData); empty: none.
  std::vector<EpsRuleOutcome> eps_rules;
  double ari = 0;  // Fed-EC's last-round clusters (noise = its own label) vs environments.
  std::vector<std::array<double, 2>> robot_projection, joiner_projection;
  std::array<double, 2> explained_variance{0, 0};
  std::vector<TransferOutcome> transfer;
  double target_loss = 0;
  std::string target_rule;
  std::vector<SweepPoint> sweep;
  std::vector<CodecOutcome> codecs;
  // Where each saved model is, relative to out_dir: (mode, robot or "central", path).
  std::vector<std::array<std::string, 3>> model_files;
  double seconds = 0;
};

// Runs every part; writes the models under out_dir/models/ and scratch server state
// under out_dir/work/ (removed when done). Errors name the part that failed.
StatusOr<ExperimentResult> RunExperiment(const ExperimentOptions& options);

// Only the fleet and result.eps_rules (no training): the eps rules on a fleet's
// embeddings, for checking a rule on fleets it was not designed on.
StatusOr<ExperimentResult> RunClusteringReport(const ExperimentOptions& options);

// The first round (1-based) whose value is <= target, or nullopt.
std::optional<int> RoundsToTarget(const std::vector<double>& average_by_round, double target);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_EXPERIMENT_H_
