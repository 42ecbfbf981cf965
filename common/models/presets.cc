#include "common/models/presets.h"

#include "common/models/badgr.h"
#include "common/models/wayfast.h"

namespace fedec::models {

const std::vector<PresetInfo>& AllPresets() {
  static const std::vector<PresetInfo> kPresets = {
      {"wayfast", ModelKind::kWayfast, 240, 424, 0},
      {"wayfast-lite", ModelKind::kWayfast, 96, 128, 0},
      {"badgr", ModelKind::kBadgr, 96, 128, 8},
      {"badgr-lite", ModelKind::kBadgr, 48, 64, 8},
  };
  return kPresets;
}

StatusOr<PresetInfo> FindPreset(const std::string& name) {
  std::string valid;
  for (const PresetInfo& p : AllPresets()) {
    if (p.name == name) return p;
    valid += (valid.empty() ? "" : ", ") + p.name;
  }
  return Status(StatusCode::kNotFound, "unknown model preset '" + name + "' (one of " + valid + ")");
}

StatusOr<std::unique_ptr<Model>> MakeModel(const std::string& name, uint64_t seed) {
  StatusOr<PresetInfo> info = FindPreset(name);
  if (!info.ok()) return info.status();
  std::unique_ptr<Model> model;
  if (info->kind == ModelKind::kWayfast) {
    const float width = name == "wayfast" ? 1.0f : 0.25f;
    model = std::make_unique<WayFast>(name, width, info->height, info->width, seed);
  } else {
    model = std::make_unique<Badgr>(name, info->height, info->width, info->horizon, seed);
  }
  return model;
}

}  // namespace fedec::models
