#include "robot/nav/geodesy.h"

#include <cmath>
#include <numbers>
#include <sstream>

namespace fedec::robot::nav {
namespace {

constexpr double kSemiMajorM = 6378137.0;
constexpr double kFlattening = 1.0 / 298.257223563;
constexpr double kEccentricity2 = kFlattening * (2 - kFlattening);
constexpr double kDegToRad = std::numbers::pi / 180;
constexpr int kLatitudeIterations = 8;

double PrimeVerticalRadius(double latitude_rad) {
  const double s = std::sin(latitude_rad);
  return kSemiMajorM / std::sqrt(1 - kEccentricity2 * s * s);
}

}  // namespace

Status ValidateGeodetic(const GeodeticPoint& p) {
  const bool ok = std::isfinite(p.latitude_deg) && std::isfinite(p.longitude_deg) &&
                  std::isfinite(p.height_m) && std::abs(p.latitude_deg) <= 90 &&
                  std::abs(p.longitude_deg) <= 180;
  if (ok) return OkStatus();
  std::ostringstream m;
  m.precision(12);
  m << "geodetic point (lat " << p.latitude_deg << " deg, lon " << p.longitude_deg << " deg, h "
    << p.height_m << " m) is not a valid WGS-84 position "
    << "(lat in [-90, 90], lon in [-180, 180], finite)";
  return InvalidArgumentError(m.str());
}

Eigen::Vector3d GeodeticToEcef(const GeodeticPoint& p) {
  const double lat = p.latitude_deg * kDegToRad, lon = p.longitude_deg * kDegToRad;
  const double n = PrimeVerticalRadius(lat);
  return {(n + p.height_m) * std::cos(lat) * std::cos(lon),
          (n + p.height_m) * std::cos(lat) * std::sin(lon),
          (n * (1 - kEccentricity2) + p.height_m) * std::sin(lat)};
}

GeodeticPoint EcefToGeodetic(const Eigen::Vector3d& e) {
  const double p = std::hypot(e.x(), e.y());
  const double lon = std::atan2(e.y(), e.x());
  // Fixed point of tan(lat) = (z + e^2 N sin(lat)) / p, from the spherical guess.
  double lat = std::atan2(e.z(), p * (1 - kEccentricity2));
  for (int i = 0; i < kLatitudeIterations; ++i) {
    const double n = PrimeVerticalRadius(lat);
    lat = std::atan2(e.z() + kEccentricity2 * n * std::sin(lat), p);
  }
  const double n = PrimeVerticalRadius(lat);
  // Valid at every latitude, unlike p / cos(lat) - N.
  const double h =
      p * std::cos(lat) + (e.z() + kEccentricity2 * n * std::sin(lat)) * std::sin(lat) - n;
  return {lat / kDegToRad, lon / kDegToRad, h};
}

StatusOr<LocalFrame> LocalFrame::Create(const GeodeticPoint& datum) {
  Status s = ValidateGeodetic(datum);
  if (!s.ok()) return s.WithContext("local frame datum");
  return LocalFrame(datum);
}

LocalFrame::LocalFrame(const GeodeticPoint& datum)
    : datum_(datum), datum_ecef_(GeodeticToEcef(datum)) {
  const double lat = datum.latitude_deg * kDegToRad, lon = datum.longitude_deg * kDegToRad;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  ecef_to_enu_ << -so, co, 0,  //
      -sl * co, -sl * so, cl,  //
      cl * co, cl * so, sl;
}

Eigen::Vector3d LocalFrame::ToEnu(const GeodeticPoint& p) const {
  return ecef_to_enu_ * (GeodeticToEcef(p) - datum_ecef_);
}

GeodeticPoint LocalFrame::ToGeodetic(const Eigen::Vector3d& enu_m) const {
  return EcefToGeodetic(datum_ecef_ + ecef_to_enu_.transpose() * enu_m);
}

StatusOr<Eigen::Vector2d> LocalFrame::ToPlanar(const GeodeticPoint& p) const {
  Status s = ValidateGeodetic(p);
  if (!s.ok()) return s.WithContext("GPS point to the local frame");
  const Eigen::Vector3d enu = ToEnu(p);
  return Eigen::Vector2d(enu.x(), enu.y());
}

}  // namespace fedec::robot::nav
