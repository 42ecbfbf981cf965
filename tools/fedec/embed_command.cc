// `fedec embed`: the mean embedding V = (1/n) sum f(I_i) of a dataset folder, printed and
// (with --json) written, with the embedder of --embedder (common/embed/embedder.h).
#include <cstdio>
#include <string>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/data/dataset.h"
#include "common/embed/embedder.h"
#include "nlohmann/json.hpp"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

int Fail(const Status& s) {
  std::fprintf(stderr, "fedec embed: %s\n", s.ToString().c_str());
  return 1;
}

}  // namespace

int RunEmbed(int argc, char** argv) {
  std::string data_dir, spec = "imagestats", json_path;
  int64_t max_samples = 0;
  base::ConfigSchema schema(
      "fedec embed",
      "Print the mean embedding of a WayFAST-format dataset folder (what a robot uploads "
      "for Fed-EC's clustering).",
      /*with_config_file=*/false);
  schema.String("data", &data_dir, "dataset folder holding data.csv (required)");
  schema.String("embedder", &spec, "imagestats (built in) or onnx:PATH (a ResNet-18 ONNX file)");
  schema.Int("max_samples", &max_samples, 0, INT64_MAX, "embed only the first N samples (0 = all)");
  schema.String("json", &json_path,
                "also write {embedding, samples, embedder, dim} as JSON to this file");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) {
    std::fprintf(stderr, "%s\n", cl.status().ToString().c_str());
    return 2;
  }
  if (cl->exit) return cl->exit_code;
  if (data_dir.empty()) {
    std::fprintf(stderr, "fedec embed: give --data DIR; see --help\n");
    return 2;
  }
  StatusOr<std::unique_ptr<embed::Embedder>> embedder = embed::MakeEmbedder(spec);
  if (!embedder.ok()) return Fail(embedder.status());
  StatusOr<std::unique_ptr<data::Dataset>> dataset = data::Dataset::Open(data_dir);
  if (!dataset.ok()) return Fail(dataset.status());
  size_t last_tenth = 0;
  auto progress = [&](size_t done, size_t total) {
    if (done * 10 / total != last_tenth || done == total) {
      last_tenth = done * 10 / total;
      std::fprintf(stderr, "\rfedec embed: %zu/%zu samples", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    }
  };
  StatusOr<std::vector<float>> mean =
      embed::MeanEmbedding(**dataset, **embedder, static_cast<size_t>(max_samples), progress);
  if (!mean.ok()) return Fail(mean.status());
  const size_t samples = max_samples > 0
                             ? std::min((*dataset)->size(), static_cast<size_t>(max_samples))
                             : (*dataset)->size();
  std::printf("embedder %s, %zu samples, %zu dims:\n", (*embedder)->name().c_str(), samples,
              mean->size());
  for (size_t k = 0; k < mean->size(); ++k) {
    std::printf("%s%.6g", k == 0 ? "" : (k % 8 == 0 ? "\n" : " "), (*mean)[k]);
  }
  std::printf("\n");
  if (!json_path.empty()) {
    nlohmann::json j = {{"embedding", *mean},
                        {"samples", samples},
                        {"embedder", (*embedder)->name()},
                        {"dim", mean->size()},
                        {"data", data_dir}};
    if (Status s = base::WriteFileAtomically(json_path, j.dump() + "\n"); !s.ok()) return Fail(s);
  }
  return 0;
}

}  // namespace fedec::tools
