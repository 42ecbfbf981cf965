// `fedec blob info FILE [--json PATH]`: what a weight blob holds.
// `fedec blob convert IN OUT --codec NAME [--zlib-level L]`: re-encode a blob.
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/base/config.h"
#include "common/base/files.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_file.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

nlohmann::json BlobJson(const std::string& path, const proto::Blob& blob, uint64_t file_bytes) {
  nlohmann::json tensors = nlohmann::json::array();
  for (const auto& t : blob.tensors) {
    tensors.push_back({{"name", t.name},
                       {"shape", t.shape},
                       {"is_parameter", t.is_parameter},
                       {"codec", proto::TensorCodecName(t.codec)},
                       {"shuffled", t.shuffled},
                       {"stored_bytes", t.stored_bytes}});
  }
  return {{"file", path},
          {"kind", blob.kind == proto::BlobKind::kFull ? "full" : "update"},
          {"base_round", blob.base_round},
          {"file_bytes", file_bytes},
          {"compressed", blob.compressed},
          {"raw_body_bytes", blob.raw_body_bytes},
          {"stored_body_bytes", blob.stored_body_bytes},
          {"tensor_count", blob.tensors.size()},
          {"elements", blob.state.TotalElements()},
          {"parameters", blob.state.ParameterElements()},
          {"l2_norm", blob.state.L2Norm()},
          {"tensors", tensors}};
}

void PrintBlob(const nlohmann::json& j) {
  std::printf("%s: %s blob, base round %llu, %llu bytes (body %llu raw, %s)\n",
              j["file"].get<std::string>().c_str(), j["kind"].get<std::string>().c_str(),
              static_cast<unsigned long long>(j["base_round"].get<uint64_t>()),
              static_cast<unsigned long long>(j["file_bytes"].get<uint64_t>()),
              static_cast<unsigned long long>(j["raw_body_bytes"].get<uint64_t>()),
              j["compressed"].get<bool>() ? "zlib" : "stored");
  std::printf("%zu tensors, %lld elements (%lld parameters), L2 norm %.6g\n",
              j["tensors"].size(), static_cast<long long>(j["elements"].get<int64_t>()),
              static_cast<long long>(j["parameters"].get<int64_t>()), j["l2_norm"].get<double>());
  for (const auto& t : j["tensors"]) {
    std::printf("  %-40s %-18s %-13s %s%10llu B%s\n", t["name"].get<std::string>().c_str(),
                t["shape"].dump().c_str(), t["codec"].get<std::string>().c_str(),
                t["shuffled"].get<bool>() ? "shuffled " : "         ",
                static_cast<unsigned long long>(t["stored_bytes"].get<uint64_t>()),
                t["is_parameter"].get<bool>() ? "" : "  (statistic)");
  }
}

int Fail(const char* what, const Status& s) {
  std::fprintf(stderr, "fedec blob %s: %s\n", what, s.ToString().c_str());
  return 1;
}

}  // namespace

int RunBlobInfo(int argc, char** argv) {
  std::string json_path;
  base::ConfigSchema schema("fedec blob info", "Print what a weight blob holds.",
                            /*with_config_file=*/false);
  schema.String("json", &json_path, "also write the description as JSON to this file");
  schema.AllowPositionals("FILE", "the weight blob to inspect");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  if (cl->positionals.size() != 1) {
    std::fprintf(stderr, "fedec blob info: expected one FILE\n%s", schema.HelpText().c_str());
    return 2;
  }
  const std::string& path = cl->positionals[0];
  StatusOr<proto::Blob> blob = proto::ReadBlob(path);
  if (!blob.ok()) return Fail("info", blob.status());
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  nlohmann::json j = BlobJson(path, *blob, ec ? 0 : file_bytes);
  PrintBlob(j);
  if (!json_path.empty()) {
    Status s = base::WriteFileAtomically(json_path, j.dump(2) + "\n");
    if (!s.ok()) return Fail("info", s);
  }
  return 0;
}

int RunBlobConvert(int argc, char** argv) {
  std::string codec_name = "fp32";
  int zlib_level = 6;
  base::ConfigSchema schema("fedec blob convert",
                            "Re-encode a weight blob IN as OUT with another tensor codec.",
                            /*with_config_file=*/false);
  schema.Choice("codec", &codec_name,
                {"fp32", "fp16", "int8", "int8-channel", "sparse-fp32", "sparse-fp16"},
                "codec of the tensors with at least 1024 elements");
  schema.Int("zlib_level", &zlib_level, 0, 9, "zlib level of the body (0 = stored)");
  schema.AllowPositionals("IN OUT", "the blob to read and the blob to write");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  if (cl->positionals.size() != 2) {
    std::fprintf(stderr, "fedec blob convert: expected IN and OUT\n%s", schema.HelpText().c_str());
    return 2;
  }
  StatusOr<proto::Blob> blob = proto::ReadBlob(cl->positionals[0]);
  if (!blob.ok()) return Fail("convert", blob.status());
  proto::BlobEncodeOptions options;
  options.codec = *proto::ParseTensorCodec(codec_name);
  options.zlib_level = zlib_level;
  Status s = proto::WriteBlobFile(cl->positionals[1], blob->state, blob->kind, blob->base_round,
                                  options);
  if (!s.ok()) return Fail("convert", s);
  return 0;
}

}  // namespace fedec::tools
