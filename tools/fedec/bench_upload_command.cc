// `fedec bench upload [--rate-mbps R] [--model PRESET] [--data DIR] [--json PATH] ...`: the
// paper's Table II through fedec's real upload path. Against real fedec-servers in this
// process (server::ServerDaemon on 127.0.0.1, keys made as `fedec keygen` makes them) and
// through proto::SendUpload over ClientSessions paced by the token bucket at R Mbit/s:
//   (a) raw data for central learning: the dataset's frames as the rosbag a robot records
//       (rosbag::WriteDatasetBag: colour and depth at the camera's rate, odometry and IMU
//       at theirs), and the dataset folder as a .tar.gz. The server has no message for raw
//       data, so they go as uploads of opaque blobs: the server stores and fsyncs every
//       byte like any upload, then refuses the blob when it commits it (REJECTED_UPDATE);
//       bags over the server's 128 MiB blob cap go in parts, one robot each;
//   (b) the Fed-EC payload, embedding plus model update, with each codec, for the
//       paper-scale model and the lite presets. The update is a real round-2 delta: round 1
//       (unmeasured, unthrottled) gives each robot the cluster model the server will take
//       its delta against; the local model is that model after N Adam steps on a synthetic
//       batch (as `fedec bench codecs --train-steps N`), encoded by robot::EncodeUpdate.
// Payloads are prepared on a worker thread while the previous one is on the wire
// (bench_upload::RunPipeline), and the CPU time and link idle time are reported. As root,
// the raw bag's first --tbf-mbytes MB and the best Fed-EC payload are sent again through a
// veth pair shaped by the kernel's tbf, the reference for the throttle.
#include <stdlib.h>

#include <cerrno>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/base/log.h"
#include "common/base/stats.h"
#include "common/data/dataset.h"
#include "common/embed/embedder.h"
#include "common/models/presets.h"
#include "common/nn/optimizer.h"
#include "tools/rosbag/dataset_bag.h"
#include "tools/sim/fleet.h"
#include "fmt/format.h"
#include "proto_bin/upload.h"
#include "robot/update_encoder.h"
#include "tools/bench_upload/bench_server.h"
#include "tools/bench_upload/codec_costs.h"
#include "tools/bench_upload/folder_archive.h"
#include "tools/bench_upload/link_pipeline.h"
#include "tools/bench_upload/setup_round.h"
#include "tools/bench_upload/tbf_namespace.h"
#include "tools/bench_upload/upload_report.h"
#include "tools/fedec/commands.h"
#include "tools/fedec/synthetic_batch.h"

namespace fedec::tools {
namespace {

using bench_upload::BenchServer;
using bench_upload::Payload;
using bench_upload::PayloadMaker;
using bench_upload::TransferRecord;
using SteadyClock = std::chrono::steady_clock;

constexpr int kRawRobots = 16;  // Parts a raw payload may take (16 x 128 MiB).

struct Flags {
  double rate_mbps = 12;
  std::string model = "wayfast";
  std::string lite_models = "wayfast-lite,badgr-lite";
  std::string codecs = "fp32,fp16,int8,topk";
  std::string data_dir;
  int frames = 300;
  double camera_hz = 15, odometry_hz = 50, imu_hz = 200;
  int train_steps = 2;
  double density = 0.01;
  int chunk_kib = 256;  // As fedec-robot sends them (robot_config.h).
  int window_chunks = proto::kDefaultWindowChunks;
  bool raw = true;
  bool tbf = true;
  double tbf_mbytes = 24;
  double raw_upload_mbytes = 0;
  std::string val_loss_cost;
  std::string val_loss_source;
  std::string val_loss_from;
  std::string json_path;
};

std::vector<std::string> SplitList(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// "fp32=0,topk=1.2" -> {fp32: 0, topk: 1.2}.
StatusOr<std::map<std::string, double>> ParseCosts(const std::string& list) {
  std::map<std::string, double> costs;
  for (const std::string& item : SplitList(list)) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      return InvalidArgumentError("--val-loss-cost: '" + item + "' is not CODEC=PERCENT");
    }
    try {
      costs[item.substr(0, eq)] = std::stod(item.substr(eq + 1));
    } catch (const std::exception&) {
      return InvalidArgumentError("--val-loss-cost: '" + item + "' has no number");
    }
  }
  return costs;
}

StatusOr<Flags> ParseFlags(int argc, char** argv, bool* exit, int* exit_code) {
  Flags f;
  base::ConfigSchema schema("fedec bench upload",
                            "Raw data against Fed-EC updates through the real upload path "
                            "at a set rate (the paper's Table II).",
                            /*with_config_file=*/false);
  schema.Double("rate_mbps", &f.rate_mbps, 0.1, 10000, "the robot's uplink in Mbit/s");
  schema.String("model", &f.model, "the paper-scale model preset");
  schema.String("lite_models", &f.lite_models, "further presets, comma-separated ('' = none)");
  schema.String("codecs", &f.codecs,
                "update codecs, comma-separated: fp32,fp16,int8,topk,topk8; a top-k codec may "
                "name its density, e.g. topk8@0.1");
  schema.String("data", &f.data_dir, "dataset folder (default: synthesise --frames frames)");
  schema.Int("frames", &f.frames, 1, 100000,
             "frames to synthesise without --data (3482 at 15 Hz make the paper's 1.8 GB bag)");
  schema.Double("camera_hz", &f.camera_hz, 0.1, 1000, "rate of the colour and depth images");
  schema.Double("odometry_hz", &f.odometry_hz, 0.1, 10000, "rate of nav_msgs/Odometry");
  schema.Double("imu_hz", &f.imu_hz, 0.1, 10000, "rate of sensor_msgs/Imu");
  schema.Int("train_steps", &f.train_steps, 1, 1000, "Adam steps making the local update");
  schema.Double("density", &f.density, 1e-5, 1.0, "top-k: fraction of each tensor sent");
  schema.Int("chunk_kib", &f.chunk_kib, 1, 4096, "upload chunk size in KiB (fedec-robot: 256)");
  schema.Int("window_chunks", &f.window_chunks, 1, 64, "chunks in flight ahead of their ACK");
  schema.Bool("raw", &f.raw, "upload the raw data (rosbag, tar.gz)");
  schema.Double("raw_upload_mbytes", &f.raw_upload_mbytes, 0, 1e6,
                "send only the first MB of each raw payload and extrapolate its time at the "
                "measured goodput (0 = send it all)");
  schema.Bool("tbf", &f.tbf, "also measure under a kernel tc tbf shaper (needs root)");
  schema.Double("tbf_mbytes", &f.tbf_mbytes, 0.1, 10000, "MB of the raw bag sent under tbf");
  schema.String("val_loss_cost", &f.val_loss_cost,
                "validation-loss cost of each codec in percent, CODEC=PCT,... (from "
                "`fedec experiment`); the best codec is the smallest within 2 %");
  schema.String("val_loss_source", &f.val_loss_source, "where --val-loss-cost comes from");
  schema.String("val_loss_from", &f.val_loss_from,
                "a `fedec experiment` JSON whose codec sweep gives each codec's cost (against "
                "its fp32 run), instead of --val-loss-cost; the source is recorded");
  schema.String("json", &f.json_path, "write the results as JSON to this file");
  ASSIGN_OR_RETURN(base::CommandLine cl, schema.Parse(argc, argv));
  *exit = cl.exit;
  *exit_code = cl.exit_code;
  return f;
}

// The base after `steps` Adam steps on a synthetic batch: the local model of a robot.
StatusOr<tensor::ModelState> TrainFrom(const std::string& preset, const tensor::ModelState& base,
                                       int steps) {
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> m, models::MakeModel(preset, 1));
  RETURN_IF_ERROR(m->LoadModelState(base));
  ASSIGN_OR_RETURN(models::PresetInfo info, models::FindPreset(preset));
  const models::Batch batch = MakeSyntheticBatch(info, 2, 3);
  m->SetTraining(true);
  nn::Adam adam(m->parameters(), {.lr = 1e-4f, .weight_decay = 1e-5f});
  nn::Tensor grad;
  for (int step = 0; step < steps; ++step) {
    m->ZeroGrad();
    const nn::Tensor& out = m->Forward(batch);
    m->Loss(batch, out, &grad);
    m->Backward(grad);
    adam.Step();
  }
  return m->ToModelState();
}

// A preset's server after round 1, and what its robots' round-2 updates start from.
struct ModelBench {
  std::string preset;
  std::unique_ptr<BenchServer> server;
  tensor::ModelState base, local;
  double setup_s = 0;
};

// The robot that uploads with `codec` ("topk8@0.2" uploads as bench-topk8-0.2).
std::string CodecRobot(std::string codec) {
  std::replace(codec.begin(), codec.end(), '@', '-');
  return "bench-" + codec;
}

StatusOr<ModelBench> SetUpModel(const std::string& preset, const std::vector<std::string>& codecs,
                                const std::vector<float>& embedding, uint64_t num_samples,
                                int train_steps) {
  const auto start = SteadyClock::now();
  ModelBench b;
  b.preset = preset;
  bench_upload::BenchServerOptions options;
  options.config.model = preset;
  options.config.embedding_dim = static_cast<int>(embedding.size());
  options.config.expected_robots = static_cast<int>(codecs.size());
  options.config.min_robots = static_cast<int>(codecs.size());
  options.config.min_pts = std::min<int>(2, static_cast<int>(codecs.size()));
  options.config.eps = std::to_string(1);  // Same embedding for all: one cluster.
  options.config.round_deadline_s = 3600;
  for (const std::string& c : codecs) options.robots.push_back(CodecRobot(c));
  for (int i = 1; i <= kRawRobots; ++i) {
    options.robots.push_back(fmt::format("bench-raw-{}", i));
    options.robots.push_back(fmt::format("bench-tgz-{}", i));
  }
  ASSIGN_OR_RETURN(b.server, BenchServer::Start(options));
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> initial, models::MakeModel(preset, 1));
  std::vector<std::string> robots;
  for (const std::string& c : codecs) robots.push_back(CodecRobot(c));
  ASSIGN_OR_RETURN(b.base, bench_upload::RunSetupRound(*b.server, robots, initial->ToModelState(),
                                                       embedding, num_samples));
  ASSIGN_OR_RETURN(b.local, TrainFrom(preset, b.base, train_steps));
  b.setup_s = base::SecondsSince(start);
  return b;
}

// The round-2 upload of `codec` for `bench`, encoded as the robot daemon encodes it.
PayloadMaker FedecMaker(const ModelBench& bench, const std::string& codec,
                        const std::vector<float>& embedding, uint64_t num_samples, double density,
                        std::map<std::string, std::string>* keep) {
  return [&bench, codec, embedding, num_samples, density, keep]() -> StatusOr<Payload> {
    Payload p;
    p.record = bench_upload::NamedRecord("fedec", bench.preset, codec);
    std::optional<tensor::ModelState> residual;
    ASSIGN_OR_RETURN(robot::UpdateCodecOptions options, robot::ParseUpdateCodec(codec, density));
    ASSIGN_OR_RETURN(p.bytes, robot::EncodeUpdate(bench.local, bench.base, 1, options, &residual));
    if (keep) (*keep)[codec] = p.bytes;
    p.server = bench.server.get();
    p.robots = {CodecRobot(codec)};
    p.round = 2;
    p.num_samples = num_samples;
    p.embedding = embedding;
    return p;
  };
}

// The first `max_bytes` bytes of the file at `path` (all of it when 0).
StatusOr<std::string> ReadPrefix(const std::string& path, uint64_t max_bytes) {
  if (max_bytes == 0) return base::ReadFile(path);
  std::ifstream in(path, std::ios::binary);
  std::string bytes(max_bytes, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(max_bytes));
  if (in.bad()) return ErrnoToStatus(errno, "reading " + path);
  bytes.resize(static_cast<size_t>(in.gcount()));
  return bytes;
}

// A raw payload of `bytes`, the first bytes of one of `whole_bytes` (0: all of it).
Payload RawPayload(const std::string& form, const std::string& codec, std::string bytes,
                   const BenchServer* server, uint64_t round, const std::vector<float>& embedding,
                   const std::string& robot_prefix, uint64_t whole_bytes = 0) {
  Payload p;
  p.record = bench_upload::NamedRecord("raw", form, codec);
  if (whole_bytes > bytes.size()) {
    p.record.whole_bytes = whole_bytes + embedding.size() * sizeof(float);
  }
  p.bytes = std::move(bytes);
  p.server = server;
  for (int i = 1; i <= kRawRobots; ++i) p.robots.push_back(fmt::format("{}{}", robot_prefix, i));
  p.round = round;
  p.embedding = embedding;
  p.refused_at_commit = true;
  return p;
}

void PrintTransfer(const TransferRecord& t, double rate_mbps) {
  if (t.whole_bytes > 0) {
    std::printf("%-5s %-12s first %llu B of %llu B sent; the whole extrapolated: %.1f s\n",
                t.what.c_str(), t.model.c_str(), static_cast<unsigned long long>(t.bytes),
                static_cast<unsigned long long>(t.whole_bytes),
                t.seconds * double(t.whole_bytes) / double(t.bytes));
  }
  const double goodput = bench_upload::GoodputMbps(t.bytes, t.seconds);
  const double link = bench_upload::GoodputMbps(t.bytes, t.sending_seconds);
  std::printf("%-5s %-12s %-4s %-12s %11llu B %7.2f s %7.3f Mbit/s (%+6.2f %%) link %7.3f "
              "(%+6.2f %%) commit %5.2f s prep cpu %5.2f s wait %5.2f s stall %4.2f s\n",
              t.what.c_str(), t.model.c_str(), t.codec.c_str(), t.link.c_str(),
              static_cast<unsigned long long>(t.bytes), t.seconds, goodput,
              (goodput / rate_mbps - 1) * 100, link, (link / rate_mbps - 1) * 100,
              t.seconds - t.sending_seconds, t.prepare_cpu_s, t.link_wait_s, t.window_stall_s);
  std::fflush(stdout);
}

// A temporary directory removed with everything in it when this goes out of scope.
class TempDir {
 public:
  static StatusOr<std::unique_ptr<TempDir>> Make() {
    char tmp[] = "/tmp/fedec_bench_upload_data_XXXXXX";
    if (mkdtemp(tmp) == nullptr) return ErrnoToStatus(errno, "making a temporary directory");
    return std::unique_ptr<TempDir>(new TempDir(tmp));
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  explicit TempDir(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

// The robot's data: the user's folder, or synthetic frames at the paper-scale model's
// input size, with its mean embedding.
struct BenchData {
  std::string dir;
  std::unique_ptr<data::Dataset> dataset;
  std::vector<float> embedding;
  uint64_t num_samples = 0;
};

StatusOr<BenchData> OpenData(const Flags& f, const std::string& work) {
  BenchData d;
  d.dir = f.data_dir;
  if (d.dir.empty()) {
    ASSIGN_OR_RETURN(models::PresetInfo info, models::FindPreset(f.model));
    sim::FleetSpec spec{1, 0, f.frames, f.frames, info.height, info.width, 1};
    std::fprintf(stderr, "synthesising %d frames of %dx%d ...\n", f.frames, spec.height,
                 spec.width);
    RETURN_IF_ERROR(sim::WriteFleet(work + "/fleet", spec, 2).status());
    d.dir = work + "/fleet/robot-01";
  }
  ASSIGN_OR_RETURN(d.dataset, data::Dataset::Open(d.dir));
  ASSIGN_OR_RETURN(std::unique_ptr<embed::Embedder> embedder, embed::MakeEmbedder("imagestats"));
  ASSIGN_OR_RETURN(d.embedding, embed::MeanEmbedding(*d.dataset, *embedder, 64));
  d.num_samples = d.dataset->size();
  return d;
}

// The kernel shaper's namespace and the server inside it, or why there is none.
struct TbfSetup {
  std::unique_ptr<bench_upload::TbfNamespace> ns;
  std::unique_ptr<BenchServer> server;
  std::string skipped;  // Why there is no reference; empty when there is one.
};

StatusOr<TbfSetup> StartTbf(const Flags& f, const std::vector<float>& embedding) {
  TbfSetup t;
  t.skipped = f.tbf ? bench_upload::TbfNamespace::WhyUnavailable() : "--tbf=false";
  if (!t.skipped.empty()) return t;
  t.ns = std::make_unique<bench_upload::TbfNamespace>(f.rate_mbps);
  t.skipped = t.ns->error();
  if (!t.skipped.empty()) return t;
  bench_upload::BenchServerOptions options;
  options.config.model = f.model;
  options.config.embedding_dim = static_cast<int>(embedding.size());
  options.listen_host = bench_upload::kTbfNamespaceAddress;
  options.netns_fd = t.ns->fd();
  for (int i = 1; i <= kRawRobots; ++i) options.robots.push_back(fmt::format("bench-tbf-{}", i));
  ASSIGN_OR_RETURN(t.server, BenchServer::Start(options));
  return t;
}

StatusOr<std::vector<ModelBench>> SetUpModels(const Flags& f, const BenchData& d) {
  std::vector<std::string> presets = {f.model};
  for (const std::string& m : SplitList(f.lite_models)) presets.push_back(m);
  std::vector<ModelBench> benches;
  for (const std::string& preset : presets) {
    std::fprintf(stderr, "%s: round 1 (setup, unthrottled) and %d training steps ...\n",
                 preset.c_str(), f.train_steps);
    StatusOr<ModelBench> b =
        SetUpModel(preset, SplitList(f.codecs), d.embedding, d.num_samples, f.train_steps);
    if (!b.ok()) return b.status().WithContext("setting up " + preset);
    std::fprintf(stderr, "%s: set up in %.1f s\n", preset.c_str(), b->setup_s);
    benches.push_back(std::move(*b));
  }
  return benches;
}

// What the raw payloads' makers record as they run, for the report and the tbf reference.
struct RawAccount {
  rosbag::BagAccount bag;
  bench_upload::Archive archive;
  std::string bag_prefix;                          // The bag's first --tbf-mbytes MB.
  std::map<std::string, std::string> paper_blobs;  // The paper-scale update of each codec.
};

// The payloads, in the order they cross the link. The makers refer to `d`, `benches` and
// `raw`, which must outlive them.
std::vector<PayloadMaker> MakePayloads(const Flags& f, const std::string& work,
                                       const BenchData& d, const std::vector<ModelBench>& benches,
                                       RawAccount* raw) {
  std::vector<PayloadMaker> makers;
  const BenchServer* raw_server = benches[0].server.get();
  const auto raw_limit = static_cast<uint64_t>(f.raw_upload_mbytes * 1e6);
  if (f.raw) {
    makers.push_back([&f, &d, work, raw, raw_server, raw_limit]() -> StatusOr<Payload> {
      const std::string path = work + "/robot.bag";
      ASSIGN_OR_RETURN(raw->bag, rosbag::WriteDatasetBag(
                                     *d.dataset, {f.camera_hz, f.odometry_hz, f.imu_hz}, path));
      ASSIGN_OR_RETURN(std::string bag, ReadPrefix(path, raw_limit));
      std::filesystem::remove(path);
      raw->bag_prefix = bag.substr(0, static_cast<size_t>(f.tbf_mbytes * 1e6));
      return RawPayload("rosbag", "none", std::move(bag), raw_server, 2, d.embedding,
                        "bench-raw-", raw->bag.file_bytes);
    });
    makers.push_back([&d, raw, raw_server, raw_limit]() -> StatusOr<Payload> {
      ASSIGN_OR_RETURN(raw->archive, bench_upload::TarGzFolder(d.dir));
      std::string bytes = std::move(raw->archive.bytes);
      const uint64_t whole = bytes.size();
      if (raw_limit > 0 && whole > raw_limit) bytes.resize(raw_limit);
      return RawPayload("tar.gz", "gzip", std::move(bytes), raw_server, 2, d.embedding,
                        "bench-tgz-", whole);
    });
  }
  for (const ModelBench& b : benches) {
    for (const std::string& codec : SplitList(f.codecs)) {
      makers.push_back(FedecMaker(b, codec, d.embedding, d.num_samples, f.density,
                                  &b == &benches[0] ? &raw->paper_blobs : nullptr));
    }
  }
  return makers;
}

// The kernel's shaper as the reference: the bag's first MB and the best payload, each
// under tbf alone and under tbf with the app bucket on top.
StatusOr<std::vector<TransferRecord>> RunTbfReference(const Flags& f, const TbfSetup& tbf,
                                                      const bench_upload::LinkOptions& link,
                                                      const bench_upload::ReportInputs& report,
                                                      const std::vector<float>& embedding,
                                                      RawAccount& raw) {
  std::vector<TransferRecord> out;
  const std::optional<TransferRecord> best = bench_upload::BestFedecTransfer(report, f.model);
  if (!tbf.server || (raw.bag_prefix.empty() && !best)) return out;
  std::vector<Payload> again;
  if (!raw.bag_prefix.empty()) {
    again.push_back(RawPayload("rosbag", "none", raw.bag_prefix, tbf.server.get(), 1, embedding,
                               "bench-tbf-"));
  }
  if (best) {
    again.push_back(RawPayload(f.model, best->codec, raw.paper_blobs[best->codec],
                               tbf.server.get(), 1, embedding, "bench-tbf-"));
    again.back().record.what = "fedec";
  }
  int robot = 0;
  for (Payload& p : again) {
    for (const char* label : {"veth+tbf", "veth+tbf+app"}) {
      p.record.link = label;
      p.robots = {fmt::format("bench-tbf-{}", ++robot)};
      p.begins.clear();
      bench_upload::LinkOptions l = link;
      l.rate_mbps = std::string(label) == "veth+tbf" ? 0 : f.rate_mbps;
      StatusOr<TransferRecord> t = bench_upload::UploadPayload(p, l);
      if (!t.ok()) return t.status().WithContext(std::string("under ") + label);
      PrintTransfer(*t, f.rate_mbps);
      out.push_back(*t);
    }
  }
  return out;
}

nlohmann::json BagJson(const Flags& f, const rosbag::BagAccount& bag) {
  auto part = [](const rosbag::StreamAccount& t) {
    return nlohmann::json{{"messages", t.messages}, {"bytes", t.serialized_bytes}};
  };
  return {{"file_bytes", bag.file_bytes},
          {"duration_s", bag.duration_s},
          {"rates_hz", {{"camera", f.camera_hz}, {"odometry", f.odometry_hz}, {"imu", f.imu_hz}}},
          {"color", part(bag.color)},
          {"depth", part(bag.depth)},
          {"odometry", part(bag.odometry)},
          {"imu", part(bag.imu)},
          {"container_bytes", f.raw ? bag.container_bytes() : 0}};
}

// What a run measured: the report's inputs (transfers, tbf reference, costs, the extra
// JSON fields) and the raw payloads' account.
struct BenchUploadResult {
  bench_upload::ReportInputs report;
  rosbag::BagAccount bag;
};

// Each codec's validation-loss cost and where it comes from: --val-loss-cost typed in, or
// the codec sweep of a `fedec experiment` JSON (--val-loss-from).
StatusOr<bench_upload::CodecCosts> LoadCosts(const Flags& f) {
  if (f.val_loss_from.empty()) {
    ASSIGN_OR_RETURN(auto typed, ParseCosts(f.val_loss_cost));
    return bench_upload::CodecCosts{std::move(typed), f.val_loss_source};
  }
  if (!f.val_loss_cost.empty()) {
    return InvalidArgumentError("give --val-loss-cost or --val-loss-from, not both");
  }
  ASSIGN_OR_RETURN(std::string text, base::ReadFile(f.val_loss_from));
  return bench_upload::CodecCostsFromExperiment(nlohmann::json::parse(text, nullptr, false),
                                                f.val_loss_from);
}

StatusOr<BenchUploadResult> Run(const Flags& f) {
  ASSIGN_OR_RETURN(const bench_upload::CodecCosts costs, LoadCosts(f));
  base::SetLogLevel(base::LogLevel::kWarning);  // The in-process servers' info lines.
  ASSIGN_OR_RETURN(std::unique_ptr<TempDir> work, TempDir::Make());
  ASSIGN_OR_RETURN(BenchData d, OpenData(f, work->path()));
  // The kernel shaper and its server come first: destroying any BenchServer stops them all.
  ASSIGN_OR_RETURN(TbfSetup tbf, StartTbf(f, d.embedding));
  ASSIGN_OR_RETURN(std::vector<ModelBench> benches, SetUpModels(f, d));
  bench_upload::LinkOptions link;
  link.rate_mbps = f.rate_mbps;
  link.chunk_bytes = static_cast<uint32_t>(f.chunk_kib) * 1024;
  link.window_chunks = f.window_chunks;
  RawAccount raw;
  const std::vector<PayloadMaker> makers = MakePayloads(f, work->path(), d, benches, &raw);
  std::fprintf(stderr, "uploading %zu payloads at %.1f Mbit/s ...\n", makers.size(), f.rate_mbps);
  ASSIGN_OR_RETURN(bench_upload::PipelineResult run,
                   bench_upload::RunPipeline(makers, link, [&](const TransferRecord& t) {
                     PrintTransfer(t, f.rate_mbps);
                   }));
  BenchUploadResult r;
  r.report.rate_mbps = f.rate_mbps;
  r.report.paper_scale_model = f.model;
  r.report.transfers = run.transfers;
  r.report.startup_s = run.startup_s;
  r.report.val_loss_cost_pct = costs.cost_pct;
  r.report.val_loss_cost_source = costs.source;
  ASSIGN_OR_RETURN(r.report.tbf_reference,
                   RunTbfReference(f, tbf, link, r.report, d.embedding, raw));
  r.report.tbf_skipped = tbf.skipped;
  nlohmann::json setup = nlohmann::json::object();
  for (const ModelBench& b : benches) setup[b.preset] = {{"setup_s", b.setup_s}};
  r.report.extra = {
      {"dataset",
       {{"dir", f.data_dir.empty() ? "synthetic" : f.data_dir},
        {"frames", d.num_samples},
        {"archive_files", raw.archive.files},
        {"archive_tar_bytes", raw.archive.tar_bytes}}},
      {"rosbag", BagJson(f, raw.bag)},
      {"update", fmt::format("round-2 delta against the round-1 cluster model after {} Adam "
                             "steps (lr 1e-4) on a synthetic batch of 2; top-k density {}",
                             f.train_steps, f.density)},
      {"setup", setup},
      {"chunk_bytes", link.chunk_bytes},
      {"window_chunks", link.window_chunks}};
  r.bag = raw.bag;
  return r;
}

void PrintSummary(const Flags& f, const BenchUploadResult& r, const nlohmann::json& out) {
  if (!r.report.tbf_skipped.empty()) {
    std::printf("kernel tbf reference skipped: %s\n", r.report.tbf_skipped.c_str());
  }
  std::printf(
      "startup (first payload prepared before the link starts) %.2f s; prepare CPU %.2f s;"
      " link idle %.2f s of %.2f s\n",
      r.report.startup_s, out["cpu"]["prepare_cpu_s"].get<double>(),
      out["cpu"]["link_idle_s"].get<double>(), out["cpu"]["link_busy_s"].get<double>());
  if (!out["ratio_raw_over_fedec"].is_null()) {
    std::printf("raw rosbag (%llu B) / Fed-EC %s (%s): %.0fx (paper: 23x)\n",
                static_cast<unsigned long long>(r.bag.file_bytes), f.model.c_str(),
                out["best_codec"].get<std::string>().c_str(),
                out["ratio_raw_over_fedec"].get<double>());
  } else {
    std::printf(
        "raw / Fed-EC: no codec with a known validation-loss cost within 2 %% "
        "(--val-loss-cost)\n");
  }
}

}  // namespace

int RunBenchUpload(int argc, char** argv) {
  bool exit = false;
  int exit_code = 0;
  StatusOr<Flags> parsed = ParseFlags(argc, argv, &exit, &exit_code);
  if (!parsed.ok()) return std::fprintf(stderr, "%s\n", parsed.status().ToString().c_str()), 2;
  if (exit) return exit_code;
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "fedec bench upload: %s\n", s.ToString().c_str());
    return 1;
  };
  StatusOr<BenchUploadResult> result = Run(*parsed);
  if (!result.ok()) return fail(result.status());
  const nlohmann::json out = bench_upload::UploadReportJson(result->report);
  PrintSummary(*parsed, *result, out);
  if (!parsed->json_path.empty()) {
    Status s = base::WriteFileAtomically(parsed->json_path, out.dump(2) + "\n");
    if (!s.ok()) return fail(s);
  }
  return 0;
}

}  // namespace fedec::tools
