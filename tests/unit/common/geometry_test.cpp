#include "common/geometry.hpp"

#include <gtest/gtest.h>

#include "common/error.hpp"

namespace mmt {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A camera 0.7 m above the floor, pitched down 40°, looking along world +y (the synthetic scene's layout).
Pose camera_in_world(double pitch_deg = 40.0, double height = 0.7) {
  const double p = pitch_deg * kDeg;
  const Eigen::Vector3d z(0, std::cos(p), -std::sin(p)), x(1, 0, 0);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  Pose cam;
  cam.orientation = Eigen::Quaterniond(r);
  cam.position = {0, -height / std::tan(p), height};
  return cam;
}

Plane floor_in_camera(const Pose& cam) {
  const Pose w2c = cam.inverse();
  Plane pl;
  pl.normal = w2c.orientation * Eigen::Vector3d::UnitZ();
  pl.d = -pl.normal.dot(w2c * Eigen::Vector3d::Zero());
  return pl;
}

TEST(Geometry, PoseInverseAndCompositionRoundTrip) {
  Pose a;
  a.position = {0.1, -0.2, 0.3};
  a.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Pose id = a * a.inverse();
  EXPECT_LT(id.position.norm(), 1e-12);
  EXPECT_LT(rotation_angle(id, Pose{}), 1e-9);
  const Eigen::Vector3d p(0.5, 0.4, -0.1);
  EXPECT_LT((a.inverse() * (a * p) - p).norm(), 1e-12);
  EXPECT_LT((a.isometry() * p - a * p).norm(), 1e-12);
}

TEST(Geometry, EnvironmentFrameRecoversTheWorldFrameFromTheFloor) {
  const Pose cam = camera_in_world();
  const Pose sensor_in_env = sensor_in_environment(floor_in_camera(cam));
  // The optical axis meets the floor at the world origin and camera x is world x, so env == world.
  EXPECT_LT(translation_distance(sensor_in_env, cam), 1e-9);
  EXPECT_LT(rotation_angle(sensor_in_env, cam), 1e-9);
}

TEST(Geometry, EnvironmentFramePutsFloorPointsAtZeroHeightAndTheCameraAbove) {
  const Pose cam = camera_in_world(37.0, 1.0);
  const Pose env = sensor_in_environment(floor_in_camera(cam));
  const Pose w2c = cam.inverse();
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(0.3, 0.2, 0), Eigen::Vector3d(-0.5, 1.0, 0)})
    EXPECT_NEAR((env * (w2c * w)).z(), 0.0, 1e-9);
  EXPECT_NEAR((env * Eigen::Vector3d::Zero()).z(), 1.0, 1e-9);
}

TEST(Geometry, FlippedFloorNormalGivesTheSameFrame) {
  const Plane pl = floor_in_camera(camera_in_world());
  const Pose a = sensor_in_environment(pl);
  const Pose b = sensor_in_environment(Plane{-pl.normal, -pl.d});
  EXPECT_LT(translation_distance(a, b), 1e-12);
  EXPECT_LT(rotation_angle(a, b), 1e-9);
}

TEST(Geometry, ExplicitOriginIsProjectedOntoTheFloor) {
  const Pose cam = camera_in_world();
  const Plane pl = floor_in_camera(cam);
  const Eigen::Vector3d above_point_in_cam = cam.inverse() * Eigen::Vector3d(0.2, 0.1, 0.5);
  const Pose env = sensor_in_environment(pl, above_point_in_cam);
  EXPECT_LT((env * (cam.inverse() * Eigen::Vector3d(0.2, 0.1, 0.0))).norm(), 1e-9);
}

TEST(Geometry, BoxRotationErrorIgnoresTheBoxSymmetries) {
  Pose a;
  a.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  Pose flipped = a;
  flipped.orientation = a.orientation * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(rotation_angle(a, flipped), M_PI, 1e-9);
  EXPECT_NEAR(box_rotation_angle(a, flipped), 0.0, 1e-6);
  Pose turned = a;
  turned.orientation = a.orientation * Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(box_rotation_angle(a, turned), 0.1, 1e-9);
}

// A half-turn about a frame off the object's origin moves the origin: the equivalent pose is P·F·S·F⁻¹, and the
// errors up to the symmetry about F are zero for it (38 mm and 180 deg without F), a small real error stays.
TEST(Geometry, SymmetryAboutAnOffCentreFrameMovesThePositionWithTheTurn) {
  Pose truth;
  truth.position = {0.3, -0.1, 0.02};
  truth.orientation = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -1, 2).normalized());
  Pose frame;  // the centre 23, 8, 15 mm from the origin, the axes turned
  frame.position = {0.023, 0.008, 0.015};
  frame.orientation = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized());
  Pose half;
  half.orientation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY());
  const Pose other = truth * frame * half * frame.inverse();
  EXPECT_GT(translation_distance(other, truth), 0.03);
  EXPECT_NEAR(rotation_angle(other, truth), M_PI, 1e-9);
  EXPECT_LT(symmetric_translation_distance(other, truth, Symmetry::Box, frame), 1e-9);
  EXPECT_LT(symmetric_rotation_angle(other, truth, Symmetry::Box, frame), 1e-6);
  EXPECT_GT(symmetric_translation_distance(other, truth, Symmetry::Box, Pose{}), 0.03);  // about the origin: no
  Pose off = other;
  off.position.x() += 0.002;
  EXPECT_NEAR(symmetric_translation_distance(off, truth, Symmetry::Box, frame), 0.002, 1e-9);
  const Pose same = closest_symmetric(off, truth, Symmetry::Box, frame);
  EXPECT_NEAR(rotation_angle(same, truth), 0.0, 1e-6);
}

TEST(Geometry, RejectsNonUnitFloorNormal) {
  EXPECT_THROW(sensor_in_environment(Plane{Eigen::Vector3d(0, 0, 2), 1.0}), ConfigError);
}

}  // namespace
}  // namespace mmt
