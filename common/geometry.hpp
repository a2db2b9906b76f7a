#pragma once
#include <string>
// Rigid poses and the environment frame (thesis §3.5.5).
// Sensor (camera) frame: x right, y down, z forward along the optical axis (OpenNI/PCL convention), metres.
// Environment frame: origin on the floor, z up along the floor normal, x the camera's x axis projected onto the
// floor, y = z × x. A Pose "a_in_b" maps coordinates in frame a to frame b: p_b = pose * p_a.
#include <Eigen/Geometry>
#include <optional>

namespace mmt {

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();                //!< m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();   //!< unit

  static Pose from_isometry(const Eigen::Isometry3d& t);
  Eigen::Isometry3d isometry() const;
  Pose inverse() const;
  Pose operator*(const Pose& rhs) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return orientation * p + position; }
};

//! Euclidean distance between the positions, m.
double translation_distance(const Pose& a, const Pose& b);
//! Geodesic angle between the orientations, rad, in [0, pi].
double rotation_angle(const Pose& a, const Pose& b);
//! Geodesic angle minimised over the proper symmetries of a box with distinct edges (identity and 180° about
//! each axis), rad: a box's pose is only defined up to these.
double box_rotation_angle(const Pose& a, const Pose& b);

//! What of an object's pose cannot be seen: nothing; a box's three half-turns about its axes; or an axial
//! object's spin about its z axis and its end-for-end flip (a can: its axis counts as a line).
enum class Symmetry { None, Box, Axial };
Symmetry parse_symmetry(const std::string& name);  //!< "none|box|axial"; ConfigError listing them otherwise
const char* symmetry_name(Symmetry s);
//! The rotation from b to a with what `symmetry` hides left out, rad: for an axial object the angle between
//! the axes as lines, for a box the least over its half-turns.
double symmetric_rotation_angle(const Pose& a, const Pose& b, Symmetry symmetry);
//! The pose among `estimate`'s symmetric equivalents closest to `reference` (its position is the estimate's): for
//! a box the identity and the half-turns about x, y and z; for an axial object `reference` turned by the least
//! rotation that takes its axis onto the estimate's as a line (the spin and the end-for-end flip are the
//! reference's); for none, the estimate.
Pose closest_symmetric(const Pose& estimate, const Pose& reference, Symmetry symmetry = Symmetry::Box);
//! The same for a symmetry about `frame`, the symmetry's frame in the object's (its origin the centre the
//! half-turns or the axis pass through, its axes the box's axes or z the axis): a mesh whose origin is not its
//! centre, or whose principal axes are turned in its frame. The equivalents of pose P are P·F·S·F⁻¹ (S the
//! symmetry's turns), so the position changes with the turn when F's origin is off the object's.
Pose closest_symmetric(const Pose& estimate, const Pose& reference, Symmetry symmetry, const Pose& frame);
double symmetric_rotation_angle(const Pose& a, const Pose& b, Symmetry symmetry, const Pose& frame);
//! The distance between the positions of `a`'s equivalent closest to `b` and `b`, m: what a symmetry about an
//! off-centre `frame` hides of the translation left out.
double symmetric_translation_distance(const Pose& a, const Pose& b, Symmetry symmetry, const Pose& frame);

//! SO(3) exponential: the unit quaternion of rotation vector `v` (axis × angle, rad); first order below 1e-12.
Eigen::Quaterniond so3_exp(const Eigen::Vector3d& v);
//! SO(3) logarithm: the rotation vector of `q` (angle in [0, π], the shorter way round).
Eigen::Vector3d so3_log(const Eigen::Quaterniond& q);

//! Signed distance from a point (box frame, m) to the surface of a box with half extents `half`: > 0 outside,
//! < 0 inside (minus the depth to the nearest face).
double signed_box_distance(const Eigen::Vector3d& p_box, const Eigen::Vector3d& half);

//! Plane n·p + d = 0, |n| = 1.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;  //!< m
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
  //! The same plane with the normal flipped, if needed, so that `viewpoint` lies on its positive side.
  Plane facing(const Eigen::Vector3d& viewpoint) const;
};

//! The environment frame from the floor plane seen by the sensor: the sensor's pose in it (T_env<-sensor).
//! The floor normal is oriented towards the sensor. The origin is `origin_in_sensor` projected onto the floor, or,
//! when not given, where the optical axis meets the floor (the foot of the sensor when the axis is parallel to it).
Pose sensor_in_environment(const Plane& floor_in_sensor,
                            const std::optional<Eigen::Vector3d>& origin_in_sensor = std::nullopt);

}  // namespace mmt
