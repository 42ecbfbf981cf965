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
#include "common/base/stats.h"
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

// One codec's row: bytes, speeds and the error it makes.
struct CodecRow {
  std::string what;
  proto::TensorCodec codec = proto::TensorCodec::kFp32;
  size_t bytes = 0;
  double encode_mb_per_s = 0, decode_mb_per_s = 0;
  double relative_l2_error = 0;
  uint64_t entropy_bound_bytes = 0;  // 0: unknown (sparse codecs).
  double density = 0;                // Top-k only; 0 otherwise.
};

// Encodes `state` with `codec`, decodes it back, and compares with `reference` (what the
// receiver should reconstruct).
CodecRow Measure(const std::string& what, const ModelState& state, const ModelState& reference,
                 proto::BlobKind kind, proto::TensorCodec codec, int zlib_level,
                 double extra_encode_s) {
  const double input_mb = double(state.TotalElements()) * 4 / 1e6;
  proto::BlobEncodeOptions options;
  options.codec = codec;
  options.zlib_level = zlib_level;
  auto start = SteadyClock::now();
  std::string blob = proto::EncodeBlob(state, kind, 1, options);
  const double encode_s = base::SecondsSince(start) + extra_encode_s;
  start = SteadyClock::now();
  StatusOr<proto::Blob> decoded = proto::DecodeBlob(blob);
  const double decode_s = base::SecondsSince(start);
  CHECK_OK(decoded.status());
  CodecRow row;
  row.what = what;
  row.codec = codec;
  row.bytes = blob.size();
  row.encode_mb_per_s = input_mb / encode_s;
  row.decode_mb_per_s = input_mb / decode_s;
  row.relative_l2_error = RelativeError(reference, decoded->state);
  row.entropy_bound_bytes = EntropyBoundBytes(state, codec);
  return row;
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

struct CodecsFlags {
  std::string model = "wayfast", json_path;
  double update_scale = 0.01, density = 0.01;
  int train_steps = 0, epochs = 1, batch = 8;
  int zlib_level = 6;
  std::string data_dir, update_path;
};

StatusOr<CodecsFlags> ParseCodecsFlags(int argc, char** argv, bool* exit, int* exit_code) {
  CodecsFlags f;
  base::ConfigSchema schema("fedec bench codecs",
                            "Bytes on the wire of a model update under each weight-blob codec.",
                            /*with_config_file=*/false);
  schema.String("model", &f.model, "model preset whose layout is used");
  schema.Double("update_scale", &f.update_scale, 1e-6, 1.0,
                "update noise per tensor, as a fraction of the tensor's RMS");
  schema.Double("density", &f.density, 1e-5, 1.0, "top-k: fraction of each tensor's entries sent");
  schema.Int("train_steps", &f.train_steps, 0, 10000,
             "if > 0, the update is this many real Adam steps (lr 1e-4, batch 2 of a "
             "synthetic batch) instead of Gaussian noise");
  schema.String("data", &f.data_dir,
                "if set, the update is --epochs of real training over this dataset folder "
                "(as a robot's round) instead of noise or --train-steps");
  schema.Int("epochs", &f.epochs, 1, 1000, "with --data: training epochs");
  schema.Int("batch", &f.batch, 1, 1024, "with --data: batch size");
  schema.String("write_update", &f.update_path,
                "also write the update (the delta against the fresh model) as an fp32 blob "
                "here, for `fedec blob info|convert`");
  schema.Int("zlib_level", &f.zlib_level, 0, 9, "zlib level of every blob body");
  schema.String("json", &f.json_path, "write the results as JSON to this file");
  ASSIGN_OR_RETURN(base::CommandLine cl, schema.Parse(argc, argv));
  *exit = cl.exit;
  *exit_code = cl.exit_code;
  return f;
}

// `steps` Adam steps of the real training loop on an in-memory batch, in place on `m`.
void TrainSteps(const std::string& preset_name, int steps, models::Model& m) {
  const models::PresetInfo preset = *models::FindPreset(preset_name);
  const models::Batch batch = MakeSyntheticBatch(preset, 2, 3);
  m.SetTraining(true);
  nn::Adam adam(m.parameters(), {.lr = 1e-4f, .weight_decay = 1e-5f});
  nn::Tensor grad;
  for (int step = 0; step < steps; ++step) {
    m.ZeroGrad();
    const nn::Tensor& out = m.Forward(batch);
    m.Loss(batch, out, &grad);
    m.Backward(grad);
    adam.Step();
    std::fprintf(stderr, "training step %d/%d\r", step + 1, steps);
  }
}

// The local model after the update the flags ask for, and the report's words for it.
struct LocalModel {
  ModelState state;
  std::string what;
};

StatusOr<LocalModel> MakeLocal(const CodecsFlags& f, const ModelState& base,
                               models::Model& net) {
  LocalModel local;
  if (!f.data_dir.empty()) {
    const models::PresetInfo preset = *models::FindPreset(f.model);
    Status trained = TrainOnDataset(f.data_dir, f.epochs, f.batch, &net, preset);
    if (!trained.ok()) return trained.WithContext("training on --data " + f.data_dir);
    local.state = net.ToModelState();
    local.what = "trained: fresh init (seed 1) + " + std::to_string(f.epochs) +
                 " epochs of the robot's trainer (batch " + std::to_string(f.batch) + ") on " +
                 f.data_dir;
  } else if (f.train_steps > 0) {
    TrainSteps(f.model, f.train_steps, net);
    local.state = net.ToModelState();
    local.what = "trained: fresh init (seed 1) + " + std::to_string(f.train_steps) +
                 " Adam steps (lr 1e-4) on a synthetic batch of 2";
  } else {
    local.state = Perturb(base, f.update_scale, 2);
    local.what = "synthetic: fresh init (seed 1) + Gaussian noise of " +
                 std::to_string(f.update_scale) + " x per-tensor RMS";
  }
  return local;
}

struct CodecsResult {
  std::string model, update_what;
  int64_t params = 0, values = 0;
  int zlib_level = 6;
  std::vector<CodecRow> rows;  // rows[0] is the fp32 blob of the model, the reference.
};

StatusOr<CodecsResult> RunCodecs(const CodecsFlags& f) {
  ASSIGN_OR_RETURN(std::unique_ptr<models::Model> net, models::MakeModel(f.model, 1));
  const ModelState base = net->ToModelState();
  ASSIGN_OR_RETURN(LocalModel local, MakeLocal(f, base, *net));
  net.reset();
  ASSIGN_OR_RETURN(const ModelState delta, proto::ComputeDelta(local.state, base));
  if (!f.update_path.empty()) {
    RETURN_IF_ERROR(proto::WriteBlobFile(f.update_path, delta, proto::BlobKind::kUpdate, 1));
  }
  std::fprintf(stderr, "model %s: %lld values; encoding ...\n", f.model.c_str(),
               static_cast<long long>(base.TotalElements()));
  CodecsResult r{f.model, local.what, base.ParameterElements(), base.TotalElements(),
                 f.zlib_level, {}};
  using proto::BlobKind;
  using proto::TensorCodec;
  const int z = f.zlib_level;
  for (TensorCodec c : {TensorCodec::kFp32, TensorCodec::kFp16, TensorCodec::kInt8}) {
    r.rows.push_back(Measure("model", local.state, local.state, BlobKind::kFull, c, z, 0));
  }
  for (TensorCodec c : {TensorCodec::kFp16, TensorCodec::kInt8, TensorCodec::kInt8PerChannel}) {
    r.rows.push_back(Measure("delta", delta, delta, BlobKind::kUpdate, c, z, 0));
  }
  proto::TopKCompressor topk({f.density, true, 1024});
  const auto start = SteadyClock::now();
  const ModelState sparse = topk.Compress(delta);
  r.rows.push_back(Measure("delta top-k + error feedback", sparse, delta, BlobKind::kUpdate,
                           TensorCodec::kSparseFp16, z, base::SecondsSince(start)));
  r.rows.back().density = f.density;
  return r;
}

double RatioVsFp32(const CodecsResult& r, double bytes) {
  return bytes > 0 ? double(r.rows[0].bytes) / bytes : 0.0;
}

nlohmann::json CodecsJson(const CodecsResult& r) {
  nlohmann::json codecs = nlohmann::json::array();
  for (const CodecRow& row : r.rows) {
    nlohmann::json j = {{"what", row.what},
                        {"codec", proto::TensorCodecName(row.codec)},
                        {"bytes", row.bytes},
                        {"encode_mb_per_s", row.encode_mb_per_s},
                        {"decode_mb_per_s", row.decode_mb_per_s},
                        {"relative_l2_error", row.relative_l2_error},
                        {"entropy_bound_bytes", row.entropy_bound_bytes},
                        {"ratio_vs_fp32_blob", RatioVsFp32(r, double(row.bytes))},
                        {"entropy_bound_ratio_vs_fp32_blob",
                         RatioVsFp32(r, double(row.entropy_bound_bytes))}};
    if (row.density > 0) j["density"] = row.density;
    codecs.push_back(std::move(j));
  }
  return {{"model", r.model},
          {"params", r.params},
          {"zlib_level", r.zlib_level},
          {"values", r.values},
          {"update", r.update_what},
          {"fp32_raw_bytes", r.values * 4},
          {"fp32_blob_bytes", r.rows[0].bytes},
          {"codecs", std::move(codecs)}};
}

void PrintCodecsTable(const CodecsResult& r) {
  std::printf("%-30s %-13s %12s %8s %10s %10s %10s %9s\n", "what", "codec", "bytes", "ratio",
              "enc MB/s", "dec MB/s", "rel.err", "bound");
  for (const CodecRow& row : r.rows) {
    std::printf("%-30s %-13s %12zu %7.2fx %10.1f %10.1f %10.2e %8.2fx\n", row.what.c_str(),
                proto::TensorCodecName(row.codec).c_str(), row.bytes, RatioVsFp32(r, double(row.bytes)),
                row.encode_mb_per_s, row.decode_mb_per_s, row.relative_l2_error,
                RatioVsFp32(r, double(row.entropy_bound_bytes)));
  }
}

}  // namespace

int RunBenchCodecs(int argc, char** argv) {
  bool exit = false;
  int exit_code = 0;
  StatusOr<CodecsFlags> f = ParseCodecsFlags(argc, argv, &exit, &exit_code);
  if (!f.ok()) return std::fprintf(stderr, "%s\n", f.status().ToString().c_str()), 2;
  if (exit) return exit_code;
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "fedec bench codecs: %s\n", s.ToString().c_str());
    return 1;
  };
  StatusOr<CodecsResult> r = RunCodecs(*f);
  if (!r.ok()) return fail(r.status());
  PrintCodecsTable(*r);
  if (!f->json_path.empty()) {
    Status s = base::WriteFileAtomically(f->json_path, CodecsJson(*r).dump(2) + "\n");
    if (!s.ok()) return fail(s);
  }
  return 0;
}

}  // namespace fedec::tools
