// `fedec nav collisions --model FILE --data DIR [--json OUT] [--batch B] [--all-rows]`: how
// well a trained BADGR model predicts collisions on a robot's held-out frames. The rows are
// the robot daemon's (and the experiment's) validation split of DIR (data::SplitDataset,
// fraction 0.2, seed 7), or every row with --all-rows (another robot's data). Every step
// that the label mask keeps is one (sigmoid of the logit, cumulative collision label) pair;
// each frame's last kept step is one (probability, whether the sequence collides) pair.
// It reports both as tools/nav/collision_quality.h does: AUC, precision and recall at
// p >= 0.5, the positive rate, the mean prediction per class.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/files.h"
#include "common/data/dataset.h"
#include "common/data/split.h"
#include "common/models/batch_builder.h"
#include "nlohmann/json.hpp"
#include "tools/nav/collision_quality.h"
#include "robot/nav/nav_model.h"
#include "tools/experiment/robot_data.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

struct CollisionFlags {
  std::string model;
  std::string preset;
  std::string data;
  std::string json_path;
  int batch = 64;
  bool all_rows = false;
};

StatusOr<nlohmann::json> Evaluate(const CollisionFlags& flags) {
  ASSIGN_OR_RETURN(robot::nav::NavModel model, robot::nav::LoadNavModel(flags.model, flags.preset));
  if (model.preset.kind != models::ModelKind::kBadgr) {
    return InvalidArgumentError("evaluating collisions: " + flags.model + " is a " +
                                model.preset.name + " model, not BADGR");
  }
  ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> dataset, data::Dataset::Open(flags.data));
  std::vector<size_t> rows;
  if (flags.all_rows) {
    for (size_t i = 0; i < dataset->size(); ++i) rows.push_back(i);
  } else {
    rows = data::SplitDataset(*dataset, experiment::kRobotValFraction,
                              experiment::kRobotSplitSeed)
               .validation;
  }
  const models::BatchBuilder builder(model.preset);
  model.model->SetTraining(false);
  nav::CollisionQuality steps, sequences;
  const int horizon = model.preset.horizon;
  models::Batch batch;
  for (size_t begin = 0; begin < rows.size(); begin += static_cast<size_t>(flags.batch)) {
    std::vector<data::Sample> samples;
    for (size_t k = begin; k < std::min(rows.size(), begin + flags.batch); ++k) {
      ASSIGN_OR_RETURN(data::Sample s, dataset->Get(rows[k]));
      samples.push_back(std::move(s));
    }
    RETURN_IF_ERROR(builder.Build(samples, /*rng=*/nullptr, &batch));
    const models::Tensor& logits = model.model->Forward(batch);
    for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
      int last = -1;
      for (int t = 0; t < horizon; ++t) {
        const int64_t k = static_cast<int64_t>(i) * horizon + t;
        if (batch.mask[k] < 0.5f) continue;
        steps.Add(1.0 / (1.0 + std::exp(-static_cast<double>(logits[k]))), batch.label[k] > 0.5f);
        last = t;
      }
      if (last < 0) continue;
      const int64_t k = static_cast<int64_t>(i) * horizon + last;
      sequences.Add(1.0 / (1.0 + std::exp(-static_cast<double>(logits[k]))),
                    batch.label[k] > 0.5f);
    }
  }
  return nlohmann::json{{"model", flags.model},
                        {"preset", model.preset.name},
                        {"data", flags.data},
                        {"rows", rows.size()},
                        {"split", flags.all_rows ? "all" : "validation"},
                        {"steps", steps.ToJson()},
                        {"sequences", sequences.ToJson()}};
}

void Print(const char* what, const nlohmann::json& q) {
  auto num = [&q](const char* k) { return q[k].is_null() ? NAN : q[k].get<double>(); };
  std::printf("%-9s %6lld pairs, %5.1f %% collide: AUC %.3f, precision %.3f, recall %.3f at "
              "p >= 0.5, mean p %.3f (collide) / %.3f (free)\n",
              what, static_cast<long long>(q["pairs"].get<int64_t>()), 100 * num("positive_rate"),
              num("auc"), num("precision_at_0_5"), num("recall_at_0_5"), num("mean_p_collided"),
              num("mean_p_free"));
}

}  // namespace

int RunNavCollisions(int argc, char** argv) {
  CollisionFlags flags;
  base::ConfigSchema schema("fedec nav collisions",
                            "How well a BADGR model predicts collisions on held-out frames "
                            "(AUC, precision, recall).",
                            /*with_config_file=*/false);
  schema.String("model", &flags.model, "a trained BADGR model's weight blob (required)");
  schema.String("preset", &flags.preset, "the model's preset; empty = inferred from the blob");
  schema.String("data", &flags.data, "a robot's dataset folder (data.csv; required)");
  schema.String("json", &flags.json_path, "write the results as JSON to this file");
  schema.Int("batch", &flags.batch, 1, 4096, "frames per forward pass");
  schema.Bool("all_rows", &flags.all_rows,
              "every row of --data, not only the validation split (another robot's data)");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  if (flags.model.empty() || flags.data.empty()) {
    std::fprintf(stderr, "fedec nav collisions: --model and --data are required\n");
    return 2;
  }
  StatusOr<nlohmann::json> out = Evaluate(flags);
  if (!out.ok()) {
    return std::fprintf(stderr, "fedec nav collisions: %s\n", out.status().ToString().c_str()), 1;
  }
  std::printf("%s on %zu %s rows of %s:\n", flags.model.c_str(), (*out)["rows"].get<size_t>(),
              (*out)["split"].get<std::string>().c_str(), flags.data.c_str());
  Print("steps", (*out)["steps"]);
  Print("sequences", (*out)["sequences"]);
  if (!flags.json_path.empty()) {
    Status s = base::WriteFileAtomically(flags.json_path, out->dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec nav collisions: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
