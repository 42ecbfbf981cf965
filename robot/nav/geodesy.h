// Geodesy: GPS goals (WGS-84 latitude, longitude, height) to the planner's local frame and
// back. The local frame is East-North-Up (ENU) on the tangent plane at a datum (the robot's
// start, typically): x = east, y = north, in metres.
//
// Exact transforms, no small-area approximation: geodetic -> ECEF with the WGS-84
// ellipsoid (a = 6378137 m, f = 1 / 298.257223563), then the ENU rotation at the datum; the
// inverse rotates back and converts ECEF -> geodetic by fixed-point iteration on the
// latitude (to < 1e-12 rad for heights within +-10 km of the ellipsoid). The round trip is
// exact to ~1e-9 m.
//
// What the planar planner sees: (east, north) of a point is its position on the datum's
// tangent plane. A ground point d metres away lies d^2 / (2 R) below that plane (0.8 m at
// 3.2 km), and its planar distance from the datum is shorter than the distance along the
// ground by about d^3 / (6 R^2): 0.1 mm at 3 km. Over the few km a robot drives that is far
// below GPS noise.
//
// Thread-safety: LocalFrame is an immutable value.
#ifndef FEDEC_ROBOT_NAV_GEODESY_H_
#define FEDEC_ROBOT_NAV_GEODESY_H_

#include "Eigen/Core"
#include "common/base/status.h"
#include "common/base/statusor.h"

namespace fedec::robot::nav {

struct GeodeticPoint {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double height_m = 0;  // Above the WGS-84 ellipsoid.
};

// kInvalidArgument naming the value unless latitude is in [-90, 90], longitude in
// [-180, 180] and all three are finite.
[[nodiscard]] Status ValidateGeodetic(const GeodeticPoint& p);

// Earth-centred, Earth-fixed coordinates in metres.
Eigen::Vector3d GeodeticToEcef(const GeodeticPoint& p);
GeodeticPoint EcefToGeodetic(const Eigen::Vector3d& ecef_m);

class LocalFrame {
 public:
  // Fails with kInvalidArgument on a datum ValidateGeodetic rejects.
  static StatusOr<LocalFrame> Create(const GeodeticPoint& datum);

  const GeodeticPoint& datum() const { return datum_; }

  // (east, north, up) in metres. REQUIRES: a valid point.
  Eigen::Vector3d ToEnu(const GeodeticPoint& p) const;
  GeodeticPoint ToGeodetic(const Eigen::Vector3d& enu_m) const;
  // (east, north) of a GPS fix or goal, validated.
  StatusOr<Eigen::Vector2d> ToPlanar(const GeodeticPoint& p) const;

 private:
  explicit LocalFrame(const GeodeticPoint& datum);

  GeodeticPoint datum_;
  Eigen::Vector3d datum_ecef_;
  Eigen::Matrix3d ecef_to_enu_;  // Rows: east, north, up unit vectors in ECEF.
};

}  // namespace fedec::robot::nav

#endif  // FEDEC_ROBOT_NAV_GEODESY_H_
