// Lighting of a synthetic scene: the sun (direction, brightness), the colour temperature
// of the light (a white-balance tint), the share of ambient light, and what is above the
// horizon (open sky, or a forest canopy).
//
// Thread-safety: a value.
#ifndef FEDEC_TOOLS_SIM_LIGHTING_H_
#define FEDEC_TOOLS_SIM_LIGHTING_H_

#include <algorithm>
#include <cmath>

#include "opencv2/core.hpp"

namespace fedec::sim {

enum class SkyKind { kOpen, kCanopy };

struct Lighting {
  float sun_azimuth_rad = 0.8f;    // From +x towards +y.
  float sun_elevation_rad = 0.7f;  // Above the horizon.
  float brightness = 1.0f;         // Scale of all light; 1 = a clear midday.
  float color_temperature_k = 6500.0f;
  float ambient = 0.35f;  // Share of light that does not depend on the normal.
  SkyKind sky = SkyKind::kOpen;
  float canopy_shade = 0.0f;  // Depth of the dappled shade under a canopy, [0, 1].

  // Unit vector towards the sun.
  cv::Vec3f SunDirection() const {
    const float c = std::cos(sun_elevation_rad);
    return {c * std::cos(sun_azimuth_rad), c * std::sin(sun_azimuth_rad),
            std::sin(sun_elevation_rad)};
  }
  // B, G, R multipliers of the light's colour: 1 at 6500 K, redder below, bluer above.
  cv::Vec3f Tint() const {
    const float t = std::clamp((color_temperature_k - 6500.0f) / 3000.0f, -1.0f, 1.0f);
    return {1.0f + 0.22f * t, 1.0f + 0.02f * t, 1.0f - 0.22f * t};
  }
};

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_LIGHTING_H_
