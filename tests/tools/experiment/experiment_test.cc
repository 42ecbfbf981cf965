// A tiny end-to-end experiment on a tiny synthetic fleet (4 robots + 1 joining, a dozen
// 48x64 samples each), plus the pieces it is made of.
#include "tools/experiment/experiment.h"

#include <unistd.h>

#include <filesystem>

#include "common/base/files.h"
#include "common/base/log.h"
#include "common/embed/embedder.h"
#include "tools/sim/fleet.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_file.h"
#include "tools/experiment/baseline_runs.h"
#include "tools/experiment/fleet_manifest.h"
#include "tools/experiment/report.h"
#include "tools/experiment/subset_folder.h"

namespace fedec::experiment {
namespace {

namespace fs = std::filesystem;

TEST(RoundsToTarget, IsTheFirstRoundAtOrBelowTheTarget) {
  EXPECT_EQ(RoundsToTarget({0.9, 0.7, 0.5, 0.4}, 0.5), 3);
  EXPECT_EQ(RoundsToTarget({0.4, 0.7}, 0.5), 1);
  EXPECT_EQ(RoundsToTarget({0.9, 0.8}, 0.5), std::nullopt);
  EXPECT_EQ(RoundsToTarget({}, 0.5), std::nullopt);
}

class TinyFleet : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    base::SetLogLevel(base::LogLevel::kWarning);  // The federation's per-upload lines.
    dir_ = new std::string(
        (fs::temp_directory_path() / ("fedec-experiment-test-" + std::to_string(::getpid())))
            .string());
    fs::remove_all(*dir_);
    sim::FleetSpec spec;
    spec.robots = 4;
    spec.new_robots = 1;
    spec.samples_min = 12;
    spec.samples_max = 16;
    spec.height = 48;
    spec.width = 64;
    ASSERT_TRUE(sim::WriteFleet(*dir_ + "/fleet", spec, 2).ok());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static ExperimentOptions Options(const std::string& out) {
    ExperimentOptions o;
    o.data_dir = *dir_ + "/fleet";
    o.out_dir = *dir_ + "/" + out;
    o.model = "badgr-lite";
    o.rounds = 2;
    o.local_epochs = 1;
    o.sweep_epochs = {1, 2};
    o.sweep_codecs = {"fp32", "int8"};
    return o;
  }
  static std::string* dir_;
};
std::string* TinyFleet::dir_ = nullptr;

TEST_F(TinyFleet, CentralTrainsOnTheUnionOfEveryRobotsTrainingSplit) {
  StatusOr<FleetManifest> fleet = ReadFleetManifest(*dir_ + "/fleet");
  ASSERT_TRUE(fleet.ok());
  StatusOr<std::unique_ptr<embed::Embedder>> embedder = embed::MakeEmbedder("imagestats");
  ASSERT_TRUE(embedder.ok());
  std::vector<RobotData> data;
  std::vector<const RobotData*> robots;
  int64_t train_rows = 0;
  for (const FleetMember& m : fleet->robots) {
    StatusOr<RobotData> r = LoadRobotData(*fleet, m, **embedder, RobotDataOptions{});
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    train_rows += static_cast<int64_t>(r->train_rows.size());
    data.push_back(std::move(*r));
  }
  for (const RobotData& r : data) robots.push_back(&r);
  StatusOr<models::PresetInfo> preset = models::FindPreset("badgr-lite");
  ASSERT_TRUE(preset.ok());
  BaselineOptions options;
  options.epochs = 1;
  StatusOr<BaselineResult> central = RunCentral(robots, *preset, options);
  ASSERT_TRUE(central.ok()) << central.status().ToString();
  EXPECT_EQ(central->train_samples, train_rows);
  EXPECT_EQ(central->models.size(), 1u);
  ASSERT_EQ(central->val_loss.size(), 1u);
  EXPECT_EQ(central->val_loss[0].size(), robots.size());
}

TEST_F(TinyFleet, LeadingRowsFolderHoldsTheKeptRowsSplitAsTheDaemonSplitsThem) {
  StatusOr<FleetManifest> fleet = ReadFleetManifest(*dir_ + "/fleet");
  ASSERT_TRUE(fleet.ok());
  StatusOr<std::unique_ptr<embed::Embedder>> embedder = embed::MakeEmbedder("imagestats");
  ASSERT_TRUE(embedder.ok());
  RobotDataOptions half;
  half.data_fraction = 0.5;
  StatusOr<RobotData> r = LoadRobotData(*fleet, fleet->robots[0], **embedder, half);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const std::string dir = *dir_ + "/subset";
  ASSERT_TRUE(WriteLeadingRowsFolder(*r, dir).ok());
  StatusOr<std::unique_ptr<data::Dataset>> subset = data::Dataset::Open(dir);
  ASSERT_TRUE(subset.ok()) << subset.status().ToString();
  EXPECT_EQ((*subset)->size(), r->train_rows.size() + r->validation_rows.size());
  EXPECT_LT((*subset)->size(), r->dataset->size());
  data::SplitIndices split = data::SplitDataset(**subset, kRobotValFraction, kRobotSplitSeed);
  EXPECT_EQ(split.train, r->train_rows);
  EXPECT_EQ(split.validation, r->validation_rows);
  // Its mean embedding, what the daemon uploads, is the one the experiment computed.
  StatusOr<std::vector<float>> embedding = embed::MeanEmbedding(**subset, **embedder);
  ASSERT_TRUE(embedding.ok());
  // Exact on every CPU: one embedder averages the same leading rows of the same files in order.
  EXPECT_EQ(*embedding, r->embedding);
}

TEST_F(TinyFleet, EndToEndWritesTheJsonFieldsReportFiguresAndModels) {
  ExperimentOptions o = Options("out");
  StatusOr<ExperimentResult> result = RunExperiment(o);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_TRUE(WriteReport(*result, o.out_dir + "/copy.json").ok());

  StatusOr<std::string> text = base::ReadFile(o.out_dir + "/experiment.json");
  ASSERT_TRUE(text.ok());
  nlohmann::json j = nlohmann::json::parse(*text);
  for (const char* mode : {"local", "central", "fedavg", "fedec"}) {
    SCOPED_TRACE(mode);
    ASSERT_TRUE(j["modes"].contains(mode));
    EXPECT_TRUE(j["modes"][mode]["avg_val_loss"].is_number());
    EXPECT_EQ(j["modes"][mode]["per_robot"].size(), 4u);  // The joiner is not in them.
  }
  for (const char* mode : {"fedavg", "fedec"}) {
    // IPR is the share of robots whose FL model beats their local model.
    int beats = 0;
    for (const auto& r : j["modes"][mode]["per_robot"]) beats += r["beats_local"].get<bool>();
    EXPECT_DOUBLE_EQ(j["modes"][mode]["ipr"].get<double>(), beats / 4.0);
  }
  EXPECT_FALSE(j["modes"]["local"].contains("ipr"));
  EXPECT_TRUE(j["clustering"]["ari"].is_number());
  EXPECT_TRUE(j["clustering"]["clusters"].is_array());
  EXPECT_EQ(j["epoch_budget"]["local"], 2);
  EXPECT_EQ(j["epoch_budget"]["fedec"], 2);
  EXPECT_EQ(j["transfer"].size(), 1u);
  EXPECT_EQ(j["epochs_sweep"]["points"].size(), 2u);
  ASSERT_EQ(j["codecs"].size(), 2u);
  EXPECT_GT(j["codecs"][0]["bytes_per_robot_per_round"].get<uint64_t>(),  // fp32 > int8.
            j["codecs"][1]["bytes_per_robot_per_round"].get<uint64_t>());
  EXPECT_EQ(j, nlohmann::json::parse(*base::ReadFile(o.out_dir + "/copy.json")));

  for (const char* file : {"report.md", "loss_per_round.png", "clusters_pca.png",
                           "epochs_sweep.png", "codec_bytes.png", "codec_loss.png"}) {
    EXPECT_TRUE(fs::exists(o.out_dir + "/" + file)) << file;
  }
  EXPECT_FALSE(fs::exists(o.out_dir + "/work"));  // Scratch server state is removed.
  StatusOr<tensor::ModelState> central =
      proto::ReadBlobFile(o.out_dir + "/models/central/central.blob");
  ASSERT_TRUE(central.ok()) << central.status().ToString();
  for (const auto& r : j["modes"]["local"]["per_robot"]) {
    const std::string id = r["id"];
    for (const char* mode : {"local", "fedavg", "fedec"}) {
      StatusOr<tensor::ModelState> m =
          proto::ReadBlobFile(o.out_dir + "/models/" + mode + "/" + id + ".blob");
      ASSERT_TRUE(m.ok()) << mode << "/" << id;
      EXPECT_TRUE(m->CheckSameLayout(*central).ok());
    }
  }
}

// IFCA with one model and CFL that never splits are FedAvg: the same training, update
// encoding, delta decoding and sample-weighted mean, so the same losses every round (up to
// the order of float sums, which is the same here: robots in input order).
TEST_F(TinyFleet, IfcaWithOneModelAndUnsplitCflAreFedAvg) {
  ExperimentOptions o = Options("degenerate");
  o.sweep_epochs.clear();
  o.sweep_codecs.clear();
  o.extra_modes = {"ifca", "cfl"};
  o.ifca_models = 1;
  o.cfl_split_ratio = 1e-6;
  StatusOr<ExperimentResult> r = RunExperiment(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->extra.size(), 2u);
  for (const ModeOutcome& m : r->extra) {
    SCOPED_TRACE(m.name);
    ASSERT_EQ(m.val_loss.size(), r->fedavg.val_loss.size());
    for (size_t round = 0; round < m.val_loss.size(); ++round) {
      for (size_t i = 0; i < m.val_loss[round].size(); ++i) {
        EXPECT_NEAR(m.val_loss[round][i], r->fedavg.val_loss[round][i],
                    1e-5 * r->fedavg.val_loss[round][i]);
      }
    }
    EXPECT_EQ(m.upload_bytes, r->fedavg.upload_bytes);
    EXPECT_EQ(m.download_bytes, r->fedavg.download_bytes);
  }
}

// An interrupted run resumed from its checkpoints: the finished modes are read back, the
// rest trained, and every figure is the one the uninterrupted run wrote.
TEST_F(TinyFleet, ResumedRunReusesFinishedModesAndMatchesAnUninterruptedRun) {
  ExperimentOptions o = Options("resume");
  o.sweep_epochs.clear();
  o.sweep_codecs.clear();
  o.extra_modes = {"cfl"};
  StatusOr<ExperimentResult> whole = RunExperiment(o);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  // As if the machine went down while Fed-EC trained: its checkpoint and later ones missing.
  fs::remove_all(o.out_dir + "/checkpoints/fedec");
  fs::remove_all(o.out_dir + "/checkpoints/cfl");
  fs::remove_all(o.out_dir + "/checkpoints/join-local");
  o.resume = true;
  std::vector<std::string> resumed_modes;
  o.progress = [&](const std::string& line) {
    const size_t at = line.find("[resume] ");
    if (at == std::string::npos) return;
    resumed_modes.push_back(line.substr(at + 9, line.find(':') - at - 9));
  };
  StatusOr<ExperimentResult> resumed = RunExperiment(o);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  EXPECT_EQ(resumed_modes, (std::vector<std::string>{"local", "central", "fedavg"}));
  nlohmann::json a = ResultToJson(*whole), b = ResultToJson(*resumed);
  EXPECT_EQ(a["modes"]["local"]["seconds"], b["modes"]["local"]["seconds"]);  // Read back.
  for (nlohmann::json* j : {&a, &b}) {
    j->erase("seconds");
    for (auto& [name, mode] : (*j)["modes"].items()) mode.erase("seconds");
  }
  // Exact on every CPU: the same build retrains Fed-EC, CFL and the joiner on the same
  // thread count, seeds and rows, and the checkpoints hold every bit of what they saved.
  EXPECT_EQ(a["modes"], b["modes"]);
  EXPECT_EQ(a["transfer"], b["transfer"]);
  EXPECT_EQ(a["clustering"], b["clustering"]);
  EXPECT_EQ(a["models"], b["models"]);
}

TEST_F(TinyFleet, IfcaSendsKModelsDownAndCflSplitsWhenUpdatesDisagree) {
  ExperimentOptions o = Options("clustered");
  o.sweep_epochs.clear();
  o.sweep_codecs.clear();
  o.extra_modes = {"ifca", "cfl"};
  o.ifca_models = 2;
  o.cfl_warmup_rounds = 0;
  o.cfl_split_ratio = 1;  // Any disagreement splits a cluster of more than 2 robots.
  StatusOr<ExperimentResult> r = RunExperiment(o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  nlohmann::json j = ResultToJson(*r);
  const double fedavg_down = j["modes"]["fedavg"]["download_bytes_per_robot_per_round"];
  const double ifca_down = j["modes"]["ifca"]["download_bytes_per_robot_per_round"];
  EXPECT_GT(fedavg_down, 0);
  // Two models of the same layout, fp32 + zlib: twice the bytes within zlib's variation.
  EXPECT_NEAR(ifca_down / fedavg_down, 2.0, 0.1);
  for (int c : r->extra[0].clusters) EXPECT_TRUE(c == 0 || c == 1) << c;
  const std::vector<int>& cfl = r->extra[1].clusters;
  EXPECT_GT(*std::max_element(cfl.begin(), cfl.end()), 0);  // At least one split.
  EXPECT_TRUE(j["modes"]["cfl"]["ipr"].is_number());
  EXPECT_EQ(j["epoch_budget"]["ifca"], 2);
  EXPECT_GT(j["untrained_avg_val_loss"].get<double>(), 0);
  ASSERT_EQ(j["clustering"]["eps_rules"].size(), 4u);
  EXPECT_EQ(j["clustering"]["eps_rules"][1]["rule"], "gap");
  EXPECT_EQ(j["clustering"]["eps_rules"][2]["rule"], "silhouette");
}

TEST_F(TinyFleet, TcpThroughTheDaemonsGivesTheSameModelsAsInproc) {
  // fedec-server and one fedec-robot process per robot, against the simulated robots:
  // same rows, seeds, training, codec and aggregation, so not a single loss may change.
  ExperimentOptions inproc = Options("inproc");
  inproc.data_fraction = 0.75;  // The daemons train on folders of the kept rows.
  inproc.sweep_epochs.clear();
  inproc.sweep_codecs.clear();
  ExperimentOptions tcp = inproc;
  tcp.out_dir = *dir_ + "/tcp";
  tcp.transport = "tcp";
  tcp.server_binary = std::string(FEDEC_BINARY_DIR) + "/server/fedec-server";
  tcp.robot_binary = std::string(FEDEC_BINARY_DIR) + "/robot/fedec-robot";
  tcp.upload_mbps = 0;  // Unthrottled: the test is about the protocol, not the link.
  StatusOr<ExperimentResult> a = RunExperiment(inproc);
  StatusOr<ExperimentResult> b = RunExperiment(tcp);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(b->fedec.val_loss.size(), 2u);
  for (size_t round = 0; round < 2; ++round) {
    for (size_t i = 0; i < a->robots.size(); ++i) {
      SCOPED_TRACE(a->robots[i].id + " round " + std::to_string(round + 1));
      // Exact on every CPU: the daemons run this build's code on one thread, as inproc (both).
      EXPECT_DOUBLE_EQ(a->fedec.val_loss[round][i], b->fedec.val_loss[round][i]);
      EXPECT_DOUBLE_EQ(a->fedavg.val_loss[round][i], b->fedavg.val_loss[round][i]);
    }
  }
  EXPECT_EQ(a->fedec.clusters, b->fedec.clusters);
  EXPECT_EQ(a->fedec.upload_bytes, b->fedec.upload_bytes);  // The blobs the server received.
  ASSERT_EQ(b->transfer.size(), 1u);
  EXPECT_EQ(a->transfer[0].cluster, b->transfer[0].cluster);
  // Exact on every CPU: the same object code on one thread and the same inputs, as above (both).
  EXPECT_DOUBLE_EQ(a->transfer[0].cluster_model_loss, b->transfer[0].cluster_model_loss);
  EXPECT_DOUBLE_EQ(a->transfer[0].fedavg_model_loss, b->transfer[0].fedavg_model_loss);
  EXPECT_DOUBLE_EQ(a->fedec_ipr, b->fedec_ipr);
}

}  // namespace
}  // namespace fedec::experiment
