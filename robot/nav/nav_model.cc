#include "robot/nav/nav_model.h"

#include "common/base/check.h"
#include "proto_bin/blob_file.h"

namespace fedec::robot::nav {
namespace {

// The layout of every preset, built once per process (the paper-scale WayFAST's 19 M weights
// are initialised for it; only the names and shapes are kept).
const tensor::ModelState& LayoutOf(const models::PresetInfo& preset) {
  static const std::vector<tensor::ModelState> kLayouts = [] {
    std::vector<tensor::ModelState> layouts;
    for (const models::PresetInfo& p : models::AllPresets()) {
      StatusOr<std::unique_ptr<models::Model>> m = models::MakeModel(p.name);
      CHECK(m.ok()) << m.status().ToString();
      tensor::ModelState s = (*m)->ToModelState();
      for (tensor::NamedTensor& t : s.tensors) t.values = {};  // Layout checks ignore them.
      layouts.push_back(std::move(s));
    }
    return layouts;
  }();
  const auto& all = models::AllPresets();
  for (size_t i = 0; i < all.size(); ++i) {
    if (all[i].name == preset.name) return kLayouts[i];
  }
  CHECK(false) << "no layout for preset " << preset.name;
  return kLayouts[0];
}

}  // namespace

StatusOr<models::PresetInfo> InferPreset(const tensor::ModelState& state) {
  std::string differences;
  for (const models::PresetInfo& p : models::AllPresets()) {
    Status same = LayoutOf(p).CheckSameLayout(state);
    if (same.ok()) return p;
    differences += "; " + p.name + ": " + std::string(same.message());
  }
  return Status(StatusCode::kNotFound,
                "the model's layout (" + std::to_string(state.tensors.size()) + " tensors, " +
                    std::to_string(state.TotalElements()) +
                    " values) is that of no known preset" + differences);
}

StatusOr<NavModel> NavModelFromState(const tensor::ModelState& state, const std::string& preset) {
  NavModel out;
  if (preset.empty()) {
    ASSIGN_OR_RETURN(out.preset, InferPreset(state));
  } else {
    ASSIGN_OR_RETURN(out.preset, models::FindPreset(preset));
  }
  RETURN_IF_ERROR(state.CheckFinite());
  ASSIGN_OR_RETURN(out.model, models::MakeModel(out.preset.name));
  RETURN_IF_ERROR(out.model->LoadModelState(state));
  out.model->SetTraining(false);
  return out;
}

StatusOr<NavModel> LoadNavModel(const std::string& path, const std::string& preset) {
  StatusOr<tensor::ModelState> state = proto::ReadBlobFile(path);
  if (!state.ok()) return state.status().WithContext("loading the navigation model " + path);
  StatusOr<NavModel> model = NavModelFromState(*state, preset);
  if (!model.ok()) return model.status().WithContext("loading the navigation model " + path);
  return model;
}

}  // namespace fedec::robot::nav
