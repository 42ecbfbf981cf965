#include "robot/nav/geodesy.h"

#include <cmath>
#include <limits>
#include <random>

#include "gtest/gtest.h"

namespace fedec::robot::nav {
namespace {

TEST(Geodesy, EcefOfKnownPoints) {
  // Published WGS-84 values: the semi-major axis, the semi-minor axis b, and 45 N 0 E.
  Eigen::Vector3d e = GeodeticToEcef({0, 0, 0});
  EXPECT_NEAR(e.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(e.y(), 0.0, 1e-6);
  e = GeodeticToEcef({90, 0, 0});
  EXPECT_NEAR(e.z(), 6356752.314245, 1e-5);
  e = GeodeticToEcef({45, 0, 0});
  EXPECT_NEAR(e.x(), 4517590.878849, 1e-5);
  EXPECT_NEAR(e.z(), 4487348.408866, 1e-5);
  e = GeodeticToEcef({0, 90, 100});
  EXPECT_NEAR(e.y(), 6378237.0, 1e-6);
}

TEST(Geodesy, EnuOffsetsMatchTheMeridianAndEquatorDegree) {
  // One degree is 110574.276 m of meridian and 111319.491 m of equator at latitude 0.
  StatusOr<LocalFrame> frame = LocalFrame::Create({0, 0, 0});
  ASSERT_TRUE(frame.ok());
  const Eigen::Vector3d north = frame->ToEnu({0.001, 0, 0});
  EXPECT_NEAR(north.y(), 110.574276, 1e-4);
  EXPECT_NEAR(north.x(), 0.0, 1e-9);
  const Eigen::Vector3d east = frame->ToEnu({0, 0.001, 0});
  EXPECT_NEAR(east.x(), 111.319491, 1e-4);
  EXPECT_NEAR(east.y(), 0.0, 1e-9);
  EXPECT_NEAR(east.z(), -111.319491 * 111.319491 / (2 * 6378137.0), 1e-6);  // Below the plane.
}

TEST(Geodesy, RoundTripThroughTheLocalFrameIsExact) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> offset_m(-5000, 5000), height_m(-50, 300);
  for (const GeodeticPoint& datum :
       {GeodeticPoint{40.1106, -88.2073, 220}, GeodeticPoint{-33.9, 151.2, 30},
        GeodeticPoint{78.2, 15.6, 10}}) {
    StatusOr<LocalFrame> frame = LocalFrame::Create(datum);
    ASSERT_TRUE(frame.ok());
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d enu(offset_m(rng), offset_m(rng), height_m(rng));
      const GeodeticPoint p = frame->ToGeodetic(enu);
      EXPECT_LT((frame->ToEnu(p) - enu).norm(), 1e-6);
      const GeodeticPoint back = EcefToGeodetic(GeodeticToEcef(p));
      EXPECT_NEAR(back.latitude_deg, p.latitude_deg, 1e-11);
      EXPECT_NEAR(back.longitude_deg, p.longitude_deg, 1e-11);
      EXPECT_NEAR(back.height_m, p.height_m, 1e-6);
    }
  }
}

TEST(Geodesy, PlanarGoalAFewHundredMetresAwayIsEastNorth) {
  StatusOr<LocalFrame> frame = LocalFrame::Create({40.1106, -88.2073, 220});
  ASSERT_TRUE(frame.ok());
  const GeodeticPoint goal = frame->ToGeodetic({120.0, -45.0, 0.0});
  StatusOr<Eigen::Vector2d> planar = frame->ToPlanar(goal);
  ASSERT_TRUE(planar.ok());
  EXPECT_NEAR(planar->x(), 120.0, 1e-6);
  EXPECT_NEAR(planar->y(), -45.0, 1e-6);
}

TEST(Geodesy, RejectsInvalidCoordinates) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const GeodeticPoint bad[] = {{90.5, 0, 0}, {-91, 0, 0}, {0, 180.01, 0}, {0, -200, 0},
                               {nan, 0, 0},  {0, nan, 0}, {0, 0, inf}};
  for (const GeodeticPoint& p : bad) {
    const Status s = ValidateGeodetic(p);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << p.latitude_deg << " " << p.longitude_deg;
    EXPECT_NE(s.message().find("not a valid WGS-84 position"), std::string_view::npos);
    EXPECT_FALSE(LocalFrame::Create(p).ok());
  }
  StatusOr<LocalFrame> frame = LocalFrame::Create({10, 10, 0});
  ASSERT_TRUE(frame.ok());
  StatusOr<Eigen::Vector2d> planar = frame->ToPlanar({95, 0, 0});
  ASSERT_FALSE(planar.ok());
  EXPECT_NE(planar.status().message().find("lat 95"), std::string_view::npos);
}

}  // namespace
}  // namespace fedec::robot::nav
