// `fedec bench codecs [--model PRESET] [--update-scale X] [--density D] [--json PATH]`:
// bytes on the wire of a model update under each weight-blob codec, against the fp32 blob
// of the model, with encode/decode speeds and the error each codec makes.
//
// The update: no trained model is needed. base = the preset freshly initialised (PyTorch
// default init, seed 1); local = base + Gaussian noise with a per-tensor standard deviation
// of update_scale x the tensor's RMS (BN statistics included), a stand-in for what local
// epochs do to a model. The JSON says so ("update": "synthetic ..."). With --train-steps
// N the update is instead N real Adam steps of the model on an in-memory batch; with
// --data DIR it is what a robot's round does: --epochs of the real trainer (augmentation,
// shuffling, Adam) over the dataset folder, from the fresh model.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <string_view>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/data/dataset.h"
#include "common/models/presets.h"
#include "common/models/trainer.h"
#include "common/nn/optimizer.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_file.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/tensor_codec.h"
#include "proto_bin/update_codec.h"
#include "tools/fedec/commands.h"
#include "tools/fedec/synthetic_batch.h"

namespace fedec::tools {
namespace {

using tensor::ModelState;
using SteadyClock = std::chrono::steady_clock;

double Seconds(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

ModelState Perturb(const ModelState& base, double scale, uint64_t seed) {
  ModelState local = base;
  std::mt19937_64 rng(seed);
  for (auto& t : local.tensors) {
    double sum_sq = 0;
    for (float v : t.values) sum_sq += double(v) * v;
    const double rms = t.values.empty() ? 0.0 : std::sqrt(sum_sq / double(t.values.size()));
    std::normal_distribution<float> noise(0.0f, static_cast<float>(scale * (rms > 0 ? rms : 1.0)));
    for (float& v : t.values) v += noise(rng);
  }
  return local;
}

// Relative L2 error of `got` against `want`.
double RelativeError(const ModelState& want, const ModelState& got) {
  double err = 0, norm = 0;
  for (size_t i = 0; i < want.tensors.size(); ++i) {
    for (size_t j = 0; j < want.tensors[i].values.size(); ++j) {
      const double d = double(want.tensors[i].values[j]) - got.tensors[i].values[j];
      err += d * d;
      norm += double(want.tensors[i].values[j]) * want.tensors[i].values[j];
    }
  }
  return norm > 0 ? std::sqrt(err / norm) : 0.0;
}

// Order-0 Shannon entropy, in bits per byte, of `bytes`: no coder that codes bytes one at
// a time without context (deflate's Huffman stage is one) stores them in fewer than
// entropy / 8 x their length.
double EntropyBitsPerByte(std::string_view bytes) {
  std::array<uint64_t, 256> counts{};
  for (unsigned char c : bytes) ++counts[c];
  double bits = 0;
  for (uint64_t c : counts) {
    if (c == 0) continue;
    const double p = double(c) / double(bytes.size());
    bits -= p * std::log2(p);
  }
  return bits;
}

// The fewest bytes any coder that gives each byte plane of each tensor (f32: 4 planes,
// binary16: 2, int8 codes: 1) its own static code could store the tensor data of `state`
// in: the sum of plane length x order-0 entropy / 8. Deflate's Huffman stage is such a
// coder, except that its tables adapt per block and it can also find repeats; for dense
// quantised weights, which have no repeats, it lands a little above this. 0 when unknown
// (sparse codecs, whose streams are not per element).
uint64_t EntropyBoundBytes(const ModelState& state, proto::TensorCodec codec) {
  if (codec == proto::TensorCodec::kSparseFp16 || codec == proto::TensorCodec::kSparseFp32) {
    return 0;
  }
  const proto::BlobEncodeOptions defaults;
  double bits = 0;
  for (const auto& t : state.tensors) {
    const int64_t n = static_cast<int64_t>(t.values.size());
    const bool lossy = n >= defaults.min_lossy_elements;
    const proto::TensorCodec c = lossy ? codec : proto::TensorCodec::kFp32;
    const int64_t dim0 = t.shape.empty() ? 1 : t.shape[0];
    const std::string data = proto::EncodeTensor(c, t.values, dim0, /*shuffled=*/true).data;
    const size_t planes = data.size() / std::max<size_t>(1, t.values.size());
    for (size_t p = 0; p < planes; ++p) {
      bits += double(n) * EntropyBitsPerByte(std::string_view(data).substr(p * n, n));
    }
  }
  return static_cast<uint64_t>(std::ceil(bits / 8));
}

struct Measured {
  nlohmann::json row;
  size_t bytes = 0;
};

// Encodes `state` with `codec`, decodes it back, and compares with `reference` (what the
// receiver should reconstruct).
int g_zlib_level = 6;

Measured Measure(const std::string& what, const ModelState& state, const ModelState& reference,
                 proto::BlobKind kind, proto::TensorCodec codec, double extra_encode_s) {
  const double input_mb = double(state.TotalElements()) * 4 / 1e6;
  proto::BlobEncodeOptions options;
  options.codec = codec;
  options.zlib_level = g_zlib_level;
  auto start = SteadyClock::now();
  std::string blob = proto::EncodeBlob(state, kind, 1, options);
  const double encode_s = Seconds(start) + extra_encode_s;
  start = SteadyClock::now();
  StatusOr<proto::Blob> decoded = proto::DecodeBlob(blob);
  const double decode_s = Seconds(start);
  CHECK_OK(decoded.status());
  Measured m;
  m.bytes = blob.size();
  m.row = {{"what", what},
           {"codec", proto::TensorCodecName(codec)},
           {"bytes", blob.size()},
           {"encode_mb_per_s", input_mb / encode_s},
           {"decode_mb_per_s", input_mb / decode_s},
           {"relative_l2_error", RelativeError(reference, decoded->state)},
           {"entropy_bound_bytes", EntropyBoundBytes(state, codec)}};
  return m;
}

// The robot's round: `epochs` of the real trainer over `dir`, in place on `model`.
Status TrainOnDataset(const std::string& dir, int epochs, int batch, models::Model* model,
                      const models::PresetInfo& preset) {
  ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> dataset, data::Dataset::Open(dir));
  models::TrainOptions options;
  options.epochs = epochs;
  options.batch_size = batch;
  options.validation_fraction = 0;
  options.progress_every_steps = 10;
  options.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  models::Trainer trainer(model, preset, options);
  return trainer.Train(*dataset).status();
}

}  // namespace

int RunBenchCodecs(int argc, char** argv) {
  std::string model = "wayfast", json_path;
  double update_scale = 0.01, density = 0.01;
  int train_steps = 0, epochs = 1, batch = 8;
  std::string data_dir, update_path;
  base::ConfigSchema schema("fedec bench codecs",
                            "Bytes on the wire of a model update under each weight-blob codec.",
                            /*with_config_file=*/false);
  schema.String("model", &model, "model preset whose layout is used");
  schema.Double("update_scale", &update_scale, 1e-6, 1.0,
                "update noise per tensor, as a fraction of the tensor's RMS");
  schema.Double("density", &density, 1e-5, 1.0, "top-k: fraction of each tensor's entries sent");
  schema.Int("train_steps", &train_steps, 0, 10000,
             "if > 0, the update is this many real Adam steps (lr 1e-4, batch 2 of a "
             "synthetic batch) instead of Gaussian noise");
  schema.String("data", &data_dir,
                "if set, the update is --epochs of real training over this dataset folder "
                "(as a robot's round) instead of noise or --train-steps");
  schema.Int("epochs", &epochs, 1, 1000, "with --data: training epochs");
  schema.Int("batch", &batch, 1, 1024, "with --data: batch size");
  schema.String("write_update", &update_path,
                "also write the update (the delta against the fresh model) as an fp32 blob "
                "here, for `fedec blob info|convert`");
  schema.Int("zlib_level", &g_zlib_level, 0, 9, "zlib level of every blob body");
  schema.String("json", &json_path, "write the results as JSON to this file");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;

  StatusOr<std::unique_ptr<models::Model>> net = models::MakeModel(model, 1);
  if (!net.ok()) return std::fprintf(stderr, "fedec bench codecs: %s\n", net.status().ToString().c_str()), 1;
  const ModelState base = (*net)->ToModelState();
  ModelState local;
  std::string update_what;
  if (!data_dir.empty()) {
    const models::PresetInfo preset = *models::FindPreset(model);
    Status trained = TrainOnDataset(data_dir, epochs, batch, net->get(), preset);
    if (!trained.ok()) {
      std::fprintf(stderr, "fedec bench codecs: training on --data %s: %s\n", data_dir.c_str(),
                   trained.ToString().c_str());
      return 1;
    }
    local = (*net)->ToModelState();
    update_what = "trained: fresh init (seed 1) + " + std::to_string(epochs) +
                  " epochs of the robot's trainer (batch " + std::to_string(batch) + ") on " +
                  data_dir;
  } else if (train_steps > 0) {
    // A trained update: Adam steps of the real training loop on an in-memory batch.
    const models::PresetInfo preset = *models::FindPreset(model);
    const models::Batch batch = MakeSyntheticBatch(preset, 2, 3);
    models::Model& m = **net;
    m.SetTraining(true);
    nn::Adam adam(m.parameters(), {.lr = 1e-4f, .weight_decay = 1e-5f});
    nn::Tensor grad;
    for (int step = 0; step < train_steps; ++step) {
      m.ZeroGrad();
      const nn::Tensor& out = m.Forward(batch);
      m.Loss(batch, out, &grad);
      m.Backward(grad);
      adam.Step();
      std::fprintf(stderr, "training step %d/%d\r", step + 1, train_steps);
    }
    local = m.ToModelState();
    update_what = "trained: fresh init (seed 1) + " + std::to_string(train_steps) +
                  " Adam steps (lr 1e-4) on a synthetic batch of 2";
  } else {
    local = Perturb(base, update_scale, 2);
    update_what = "synthetic: fresh init (seed 1) + Gaussian noise of " +
                  std::to_string(update_scale) + " x per-tensor RMS";
  }
  net->reset();
  const ModelState delta = *proto::ComputeDelta(local, base);
  if (!update_path.empty()) {
    Status s = proto::WriteBlobFile(update_path, delta, proto::BlobKind::kUpdate, 1);
    if (!s.ok()) return std::fprintf(stderr, "fedec bench codecs: %s\n", s.ToString().c_str()), 1;
  }
  std::fprintf(stderr, "model %s: %lld values; encoding ...\n", model.c_str(),
               static_cast<long long>(base.TotalElements()));

  std::vector<Measured> rows;
  rows.push_back(Measure("model", local, local, proto::BlobKind::kFull, proto::TensorCodec::kFp32, 0));
  const double fp32_bytes = double(rows[0].bytes);
  rows.push_back(Measure("model", local, local, proto::BlobKind::kFull, proto::TensorCodec::kFp16, 0));
  rows.push_back(Measure("model", local, local, proto::BlobKind::kFull, proto::TensorCodec::kInt8, 0));
  rows.push_back(Measure("delta", delta, delta, proto::BlobKind::kUpdate, proto::TensorCodec::kFp16, 0));
  rows.push_back(Measure("delta", delta, delta, proto::BlobKind::kUpdate, proto::TensorCodec::kInt8, 0));
  rows.push_back(
      Measure("delta", delta, delta, proto::BlobKind::kUpdate, proto::TensorCodec::kInt8PerChannel, 0));
  {
    proto::TopKCompressor topk({density, true, 1024});
    auto start = SteadyClock::now();
    ModelState sparse = topk.Compress(delta);
    const double topk_s = Seconds(start);
    Measured m = Measure("delta top-k + error feedback", sparse, delta, proto::BlobKind::kUpdate,
                         proto::TensorCodec::kSparseFp16, topk_s);
    m.row["density"] = density;
    rows.push_back(m);
  }
  nlohmann::json out = {{"model", model},
                        {"params", base.ParameterElements()},
                        {"zlib_level", g_zlib_level},
                        {"values", base.TotalElements()},
                        {"update", update_what},
                        {"fp32_raw_bytes", base.TotalElements() * 4},
                        {"fp32_blob_bytes", rows[0].bytes},
                        {"codecs", nlohmann::json::array()}};
  std::printf("%-30s %-13s %12s %8s %10s %10s %10s %9s\n", "what", "codec", "bytes", "ratio",
              "enc MB/s", "dec MB/s", "rel.err", "bound");
  for (Measured& m : rows) {
    m.row["ratio_vs_fp32_blob"] = fp32_bytes / double(m.bytes);
    const double bound = m.row["entropy_bound_bytes"].get<double>();
    m.row["entropy_bound_ratio_vs_fp32_blob"] = bound > 0 ? fp32_bytes / bound : 0.0;
    std::printf("%-30s %-13s %12zu %7.2fx %10.1f %10.1f %10.2e %8.2fx\n",
                m.row["what"].get<std::string>().c_str(), m.row["codec"].get<std::string>().c_str(),
                m.bytes, m.row["ratio_vs_fp32_blob"].get<double>(),
                m.row["encode_mb_per_s"].get<double>(), m.row["decode_mb_per_s"].get<double>(),
                m.row["relative_l2_error"].get<double>(),
                m.row["entropy_bound_ratio_vs_fp32_blob"].get<double>());
    out["codecs"].push_back(m.row);
  }
  if (!json_path.empty()) {
    Status s = base::WriteFileAtomically(json_path, out.dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec bench codecs: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
