// `fedec compare-labels`: how close imported labels come to the simulator's for the same
// frames (tools/recording_check/label_agreement.h): path-mask IoU and mu/nu error per
// terrain; with --mixed-out, also the imported dataset with the truth's labels on its
// validation rows (validation_mix.h), for comparing federations on the same truth.
#include <cstdio>
#include <string>

#include "common/base/config.h"
#include "common/data/dataset.h"
#include "nlohmann/json.hpp"
#include "tools/experiment/robot_data.h"
#include "tools/fedec/commands.h"
#include "tools/fedec/json_command.h"
#include "tools/recording_check/label_agreement.h"
#include "tools/recording_check/validation_mix.h"

namespace fedec::tools {
namespace {

nlohmann::json AgreementJson(const recording_check::LabelAgreement& a) {
  nlohmann::json terrains = nlohmann::json::object();
  for (const auto& [name, e] : a.terrains) {
    terrains[name] = {{"pixels", e.pixels},    {"truth_mu", e.truth_mu}, {"truth_nu", e.truth_nu},
                      {"mu_mae", e.mu_mae()},  {"nu_mae", e.nu_mae()},   {"mu_bias", e.mu_bias()},
                      {"nu_bias", e.nu_bias()}};
  }
  return {{"frames", a.frames},
          {"frames_with_path", a.frames_with_path},
          {"pooled_iou", a.pooled_iou()},
          {"mean_iou", a.mean_iou()},
          {"truth_pixels", a.truth_pixels},
          {"imported_pixels", a.imported_pixels},
          {"intersection_pixels", a.intersection_pixels},
          {"terrains", terrains}};
}

}  // namespace

int RunCompareLabels(int argc, char** argv) {
  std::string truth_dir, imported_dir, mixed_out, json_path;
  base::ConfigSchema schema(
      "fedec compare-labels",
      "Compare the labels `fedec import` made from a synthetic raw log (fedec synth "
      "--raw-bags) with the simulator's labels of the same frames: path-mask IoU, and the "
      "mu/nu error per terrain on the pixels both paint.",
      /*with_config_file=*/false);
  schema.String("truth", &truth_dir, "the raw log's truth dataset folder (required)");
  schema.String("imported", &imported_dir, "the folder fedec import wrote (required)");
  schema.String("mixed_out", &mixed_out,
                "also write the imported dataset with the truth's labels on the validation "
                "rows (fedec-robot's split) to this folder");
  schema.String("json", &json_path, "also write the results as JSON to this file");
  return RunJsonCommand(
      "fedec compare-labels", schema, argc, argv, &json_path, [&]() -> StatusOr<nlohmann::json> {
        if (truth_dir.empty() || imported_dir.empty()) {
          return InvalidArgumentError("give --truth DIR and --imported DIR");
        }
        ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> truth, data::Dataset::Open(truth_dir));
        ASSIGN_OR_RETURN(std::unique_ptr<data::Dataset> imported,
                         data::Dataset::Open(imported_dir));
        ASSIGN_OR_RETURN(recording_check::LabelAgreement a,
                         recording_check::CompareLabels(*truth, *imported));
        nlohmann::json out = AgreementJson(a);
        out["truth"] = truth_dir;
        out["imported"] = imported_dir;
        if (!mixed_out.empty()) {
          ASSIGN_OR_RETURN(
              recording_check::MixReport mix,
              recording_check::WriteValidationMix(*truth, *imported, experiment::kRobotValFraction,
                                                  experiment::kRobotSplitSeed, mixed_out));
          out["mixed"] = {{"dir", mixed_out},
                          {"train_rows", mix.train_rows},
                          {"validation_rows", mix.validation_rows},
                          {"validation_row_indices", mix.validation_indices}};
        }
        return out;
      });
}

}  // namespace fedec::tools
