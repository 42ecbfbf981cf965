// NavModel: a trained WayFAST or BADGR model loaded for driving. A model file is a weight
// blob (proto_bin/blob_file.h; a robot's state-dir model.blob or an experiment's
// OUT/models/<mode>/<robot>.blob): an ordered list of named fp32 tensors with no preset
// name in it. The preset is inferred by matching the file's layout (tensor names, order and
// shapes) against that of models::MakeModel(preset) for every known preset; the presets'
// layouts are pairwise different (wayfast and wayfast-lite differ in every channel count),
// so at most one matches. A preset given by the caller is checked against the file instead.
//
// Thread-safety: the functions are thread-safe; the returned model is not.
#ifndef FEDEC_ROBOT_NAV_NAV_MODEL_H_
#define FEDEC_ROBOT_NAV_NAV_MODEL_H_

#include <memory>
#include <string>

#include "common/base/statusor.h"
#include "common/models/model.h"
#include "common/models/presets.h"
#include "common/tensor/model_state.h"

namespace fedec::robot::nav {

// The preset whose layout `state` has; kNotFound lists, per preset, the first difference.
StatusOr<models::PresetInfo> InferPreset(const tensor::ModelState& state);

struct NavModel {
  models::PresetInfo preset;
  std::unique_ptr<models::Model> model;  // In evaluation mode, the file's weights loaded.
};

// `preset` empty = infer it. Errors name the file: unreadable, not a blob, non-finite
// weights, or a layout of no preset (or not of the one given).
StatusOr<NavModel> LoadNavModel(const std::string& path, const std::string& preset = "");
// The same from a state in memory.
StatusOr<NavModel> NavModelFromState(const tensor::ModelState& state,
                                     const std::string& preset = "");

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_NAV_MODEL_H_
