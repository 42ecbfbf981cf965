#include "tools/sim/environment.h"

#include <cmath>
#include <string>

#include "tools/sim/angles.h"
#include "tools/sim/noise.h"
#include "fmt/format.h"

namespace fedec::sim {
namespace {

constexpr float kHalfSizeM = 30.0f;
constexpr float kCellM = 0.1f;

float U(Rng& rng, double lo, double hi) { return static_cast<float>(rng.Uniform(lo, hi)); }

cv::Vec3f Jitter(Rng& rng, cv::Vec3f bgr, float amount) {
  const float k = 1.0f + U(rng, -amount, amount);
  return bgr * k;
}

// A sinuous band: points within half_width of y' = amp sin(x' / wavelength + phase) in a
// frame rotated by `angle` and shifted by `offset`.
struct Band {
  float angle, offset, amp, wavelength, phase, half_width;
  bool Contains(float x, float y) const {
    const float c = std::cos(angle), s = std::sin(angle);
    const float u = c * x + s * y, w = -s * x + c * y - offset;
    return std::abs(w - amp * std::sin(u / wavelength + phase)) <= half_width;
  }
};

Band RandomBand(Rng& rng, float half_width, float amp) {
  return {U(rng, 0, kPi), U(rng, -18, 18), U(rng, 0, amp),
          U(rng, 4, 9),   U(rng, 0, 6.3),  half_width};
}

// Calls fn(x, y) -> TerrainId for every cell.
template <typename Fn>
void PaintCells(World& world, Fn fn) {
  for (int iy = 0; iy < world.cells(); ++iy) {
    for (int ix = 0; ix < world.cells(); ++ix) {
      world.SetCell(ix, iy, fn(world.CellCentre(ix), world.CellCentre(iy)));
    }
  }
}

Obstacle Cylinder(ObstacleKind kind, float x, float y, float r, float h, cv::Vec3f albedo) {
  Obstacle o;
  o.kind = kind;
  o.shape = Shape::kCylinder;
  o.x = x;
  o.y = y;
  o.radius = r;
  o.z_min = 0;
  o.z_max = h;
  o.albedo = albedo;
  return o;
}

Obstacle Box(ObstacleKind kind, float x, float y, float hx, float hy, float h, float yaw,
             cv::Vec3f albedo) {
  Obstacle o;
  o.kind = kind;
  o.shape = Shape::kBox;
  o.x = x;
  o.y = y;
  o.half_x = hx;
  o.half_y = hy;
  o.z_min = 0;
  o.z_max = h;
  o.yaw = yaw;
  o.albedo = albedo;
  return o;
}

Obstacle Bush(Rng& rng, float x, float y) {
  Obstacle o;
  o.kind = ObstacleKind::kBush;
  o.shape = Shape::kEllipsoid;
  o.x = x;
  o.y = y;
  o.half_x = U(rng, 0.4, 1.0);
  o.half_y = U(rng, 0.4, 1.0);
  o.z_min = -0.1f;
  o.z_max = U(rng, 0.5, 1.3);
  o.yaw = U(rng, 0, kPi);
  o.albedo = Jitter(rng, {0.13f, 0.42f, 0.24f}, 0.15f);  // The lawn's green.
  return o;
}

cv::Vec2f RandomPoint(Rng& rng) {
  return {U(rng, -kHalfSizeM + 1, kHalfSizeM - 1), U(rng, -kHalfSizeM + 1, kHalfSizeM - 1)};
}

void BuildForest(World& w, Rng& rng) {
  const uint64_t seed = rng.Next();
  Band trails[3] = {RandomBand(rng, 0.9f, 4), RandomBand(rng, 0.8f, 4), RandomBand(rng, 0.7f, 3)};
  const float undergrowth = U(rng, 0.47, 0.55);
  PaintCells(w, [&](float x, float y) {
    for (const Band& b : trails)
      if (b.Contains(x, y)) return TerrainId::kDirt;
    if (FractalNoise(x / 5, y / 5, 3, seed + 1) > 0.7f) return TerrainId::kMud;
    if (FractalNoise(x / 6, y / 6, 3, seed) > undergrowth) return TerrainId::kUndergrowth;
    return TerrainId::kLeafLitter;
  });
  auto& obs = w.obstacles();
  for (int i = 0; i < 220; ++i) {
    cv::Vec2f p = RandomPoint(rng);
    if (w.TerrainAt(p[0], p[1]) == TerrainId::kDirt) continue;
    obs.push_back(Cylinder(ObstacleKind::kTreeTrunk, p[0], p[1], U(rng, 0.12, 0.35), U(rng, 6, 12),
                           Jitter(rng, {0.16f, 0.22f, 0.28f}, 0.25f)));
  }
  for (int i = 0; i < 160; ++i) {
    cv::Vec2f p = RandomPoint(rng);
    if (w.TerrainAt(p[0], p[1]) == TerrainId::kUndergrowth) obs.push_back(Bush(rng, p[0], p[1]));
  }
  for (int i = 0; i < 45; ++i) {
    cv::Vec2f p = RandomPoint(rng);
    Obstacle o;
    o.kind = ObstacleKind::kLowBranch;
    o.shape = Shape::kBar;
    o.x = p[0];
    o.y = p[1];
    const float r = U(rng, 0.04, 0.08), h = U(rng, 0.28, 0.42);
    o.z_min = h - r;
    o.z_max = h + r;
    o.half_length = U(rng, 0.8, 1.8);
    o.yaw = U(rng, 0, kPi);
    o.albedo = Jitter(rng, {0.14f, 0.22f, 0.30f}, 0.2f);
    obs.push_back(o);
  }
  Lighting& l = w.lighting();
  l.sun_azimuth_rad = U(rng, -kPi, kPi);
  l.sun_elevation_rad = U(rng, 0.5, 1.1);
  l.brightness = U(rng, 0.55, 0.72);
  l.color_temperature_k = U(rng, 4800, 5600);
  l.ambient = 0.5f;
  l.sky = SkyKind::kCanopy;
  l.canopy_shade = U(rng, 0.35, 0.5);
}

void BuildPark(World& w, Rng& rng) {
  Band walks[2] = {RandomBand(rng, 1.0f, 0), RandomBand(rng, 1.0f, 0)};
  Band dirt = RandomBand(rng, 0.6f, 3);
  cv::Vec3f pits[3];
  for (auto& pit : pits) pit = cv::Vec3f(U(rng, -20, 20), U(rng, -20, 20), U(rng, 3, 6));
  PaintCells(w, [&](float x, float y) {
    for (const Band& b : walks)
      if (b.Contains(x, y)) return TerrainId::kConcrete;
    if (dirt.Contains(x, y)) return TerrainId::kDirt;
    for (const auto& pit : pits) {
      if (std::hypot(x - pit[0], y - pit[1]) < pit[2]) return TerrainId::kSand;
    }
    return TerrainId::kGrass;
  });
  auto& obs = w.obstacles();
  for (int i = 0; i < 40; ++i) {
    cv::Vec2f p = RandomPoint(rng);
    if (w.TerrainAt(p[0], p[1]) != TerrainId::kGrass) continue;
    obs.push_back(Cylinder(ObstacleKind::kTreeTrunk, p[0], p[1], U(rng, 0.2, 0.45), U(rng, 5, 9),
                           Jitter(rng, {0.18f, 0.25f, 0.32f}, 0.2f)));
  }
  for (int i = 0; i < 25; ++i) {
    cv::Vec2f p = RandomPoint(rng);
    if (w.TerrainAt(p[0], p[1]) == TerrainId::kGrass) obs.push_back(Bush(rng, p[0], p[1]));
  }
  for (int i = 0; i < 120 && obs.size() < 110; ++i) {
    cv::Vec2f p = RandomPoint(rng);
    const TerrainId t = w.TerrainAt(p[0] + 1.3f, p[1]);
    if (t != TerrainId::kConcrete || w.TerrainAt(p[0], p[1]) != TerrainId::kGrass) continue;
    const int pick = static_cast<int>(rng.Int(0, 2));
    if (pick == 0) {
      obs.push_back(Cylinder(ObstacleKind::kLightPole, p[0], p[1], 0.08f, 5.0f,
                             Jitter(rng, {0.42f, 0.42f, 0.44f}, 0.1f)));
    } else if (pick == 1) {
      obs.push_back(Box(ObstacleKind::kBench, p[0], p[1], 0.9f, 0.3f, 0.45f, U(rng, 0, kPi),
                        Jitter(rng, {0.14f, 0.24f, 0.36f}, 0.15f)));
    } else {
      obs.push_back(Cylinder(ObstacleKind::kFireHydrant, p[0], p[1], 0.15f, 0.7f,
                             Jitter(rng, {0.10f, 0.12f, 0.72f}, 0.1f)));
    }
  }
  Lighting& l = w.lighting();
  l.sun_azimuth_rad = U(rng, -kPi, kPi);
  l.sun_elevation_rad = U(rng, 0.9, 1.2);
  l.brightness = U(rng, 1.0, 1.1);
  l.color_temperature_k = U(rng, 5600, 6600);
  l.ambient = 0.35f;
  l.sky = SkyKind::kOpen;
}

void BuildParking(World& w, Rng& rng) {
  const uint64_t seed = rng.Next();
  const float row_pitch = 13.0f, stall = U(rng, 2.5, 2.9), line = 0.12f;
  const float gravel = U(rng, 0.68, 0.76);
  PaintCells(w, [&](float x, float y) {
    const float ry = std::fmod(y + 100 * row_pitch, row_pitch);  // In [0, row_pitch).
    if (ry < 3.0f) return TerrainId::kConcrete;                  // Islands and walks.
    if (FractalNoise(x / 7, y / 7, 2, seed) > gravel) return TerrainId::kGravel;
    const bool in_stalls = ry < 8.0f;  // Stalls 5 m deep along each island.
    const float sx = std::fmod(x + 100 * stall, stall);
    if (in_stalls && sx < line) return TerrainId::kPaint;
    if (std::abs(ry - 10.5f) < 0.06f) return TerrainId::kPaint;  // Lane centre line.
    return TerrainId::kAsphalt;
  });
  auto& obs = w.obstacles();
  static const cv::Vec3f kPaints[] = {{0.1f, 0.1f, 0.6f},    {0.55f, 0.25f, 0.1f},
                                      {0.85f, 0.86f, 0.86f}, {0.06f, 0.06f, 0.07f},
                                      {0.6f, 0.6f, 0.62f},   {0.15f, 0.3f, 0.15f}};
  for (float y0 = -kHalfSizeM; y0 < kHalfSizeM; y0 += row_pitch) {
    for (float x = -kHalfSizeM + stall / 2; x < kHalfSizeM; x += stall) {
      if (!rng.Bernoulli(0.55)) continue;
      const float y = y0 + 3.0f + 2.5f + U(rng, -0.2, 0.2);
      obs.push_back(Box(ObstacleKind::kParkedCar, x + U(rng, -0.1, 0.1), y, 0.9f, 2.3f, 1.45f,
                        U(rng, -0.05, 0.05), Jitter(rng, kPaints[rng.Int(0, 5)], 0.1f)));
    }
    for (int k = 0; k < 3; ++k) {
      obs.push_back(Cylinder(ObstacleKind::kLightPole, U(rng, -28, 28), y0 + 1.5f, 0.1f, 7.0f,
                             Jitter(rng, {0.40f, 0.40f, 0.42f}, 0.1f)));
    }
    if (rng.Bernoulli(0.6)) {
      obs.push_back(Cylinder(ObstacleKind::kFireHydrant, U(rng, -28, 28), y0 + 2.6f, 0.15f, 0.7f,
                             Jitter(rng, {0.10f, 0.55f, 0.85f}, 0.1f)));
    }
  }
  for (int k = 0; k < 3; ++k) {
    cv::Vec2f p = RandomPoint(rng);
    obs.push_back(Box(ObstacleKind::kWall, p[0], p[1], U(rng, 5, 10), 0.15f, 2.5f, U(rng, 0, kPi),
                      Jitter(rng, {0.55f, 0.56f, 0.58f}, 0.1f)));
  }
  Lighting& l = w.lighting();
  l.sun_azimuth_rad = U(rng, -kPi, kPi);
  l.sun_elevation_rad = U(rng, 0.5, 0.8);
  l.brightness = U(rng, 0.8, 0.9);
  l.color_temperature_k = U(rng, 6600, 7600);
  l.ambient = 0.42f;
  l.sky = SkyKind::kOpen;
}

}  // namespace

const char* EnvironmentName(Environment environment) {
  switch (environment) {
    case Environment::kForest:
      return "forest";
    case Environment::kPark:
      return "park";
    case Environment::kParking:
      return "parking";
  }
  return "?";
}

StatusOr<Environment> ParseEnvironment(std::string_view name) {
  for (Environment e : AllEnvironments()) {
    if (name == EnvironmentName(e)) return e;
  }
  return InvalidArgumentError(
      fmt::format("unknown environment '{}' (known: forest, park, parking)", name));
}

std::span<const Environment> AllEnvironments() {
  static const Environment kAll[] = {Environment::kForest, Environment::kPark,
                                     Environment::kParking};
  return kAll;
}

std::unique_ptr<World> BuildWorld(Environment environment, Rng& rng) {
  auto world =
      std::make_unique<World>(EnvironmentName(environment), kHalfSizeM, kCellM, rng.Next());
  switch (environment) {
    case Environment::kForest:
      BuildForest(*world, rng);
      break;
    case Environment::kPark:
      BuildPark(*world, rng);
      break;
    case Environment::kParking:
      BuildParking(*world, rng);
      break;
  }
  return world;
}

CameraSpec VaryCamera(const CameraSpec& base, Rng& rng) {
  CameraSpec spec = base;
  spec.pitch_deg += U(rng, -2.0, 2.0);
  return spec;
}

}  // namespace fedec::sim
