// The model presets of DESIGN.md §4 / MODELS.md, by name:
//   wayfast       WayFAST width 1.0 at 240x424   19,127,074 parameters
//   wayfast-lite  WayFAST width 0.25 at 96x128    1,200,778 parameters
//   badgr         BADGR at 96x128, horizon 8      2,441,217 parameters
//   badgr-lite    BADGR at 48x64, horizon 8         540,673 parameters
// (the PyTorch peer's `--count`).
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_MODELS_PRESETS_H_
#define FEDEC_COMMON_MODELS_PRESETS_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/models/model.h"

namespace fedec::models {

enum class ModelKind { kWayfast, kBadgr };

struct PresetInfo {
  std::string name;
  ModelKind kind;
  int height;   // Input image size.
  int width;
  int horizon;  // BADGR action steps (0 for WayFAST).
};

// Every preset, in a stable order.
const std::vector<PresetInfo>& AllPresets();

// kNotFound names the preset and lists the valid ones.
StatusOr<PresetInfo> FindPreset(const std::string& name);

// A freshly initialised model (PyTorch's default initialisation from `seed`).
StatusOr<std::unique_ptr<Model>> MakeModel(const std::string& name, uint64_t seed = 0);

}  // namespace fedec::models

#endif  // FEDEC_COMMON_MODELS_PRESETS_H_
