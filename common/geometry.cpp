#include "common/geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

#include "common/error.hpp"

namespace mmt {

Pose Pose::from_isometry(const Eigen::Isometry3d& t) {
  Pose p;
  p.position = t.translation();
  p.orientation = Eigen::Quaterniond(t.rotation()).normalized();
  return p;
}

Eigen::Isometry3d Pose::isometry() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = orientation.toRotationMatrix();
  t.translation() = position;
  return t;
}

Pose Pose::inverse() const {
  Pose p;
  p.orientation = orientation.conjugate();
  p.position = -(p.orientation * position);
  return p;
}

Pose Pose::operator*(const Pose& rhs) const {
  Pose p;
  p.orientation = (orientation * rhs.orientation).normalized();
  p.position = orientation * rhs.position + position;
  return p;
}

double translation_distance(const Pose& a, const Pose& b) { return (a.position - b.position).norm(); }

double rotation_angle(const Pose& a, const Pose& b) {
  const double c = std::abs(a.orientation.normalized().dot(b.orientation.normalized()));
  return 2.0 * std::acos(std::clamp(c, 0.0, 1.0));
}

namespace {
// A box's proper symmetries: the identity and the half-turns about its three axes.
const std::array<Eigen::Quaterniond, 4> kBoxSymmetries = {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(0, 1, 0, 0),
                                                          Eigen::Quaterniond(0, 0, 1, 0), Eigen::Quaterniond(0, 0, 0, 1)};
}  // namespace

double box_rotation_angle(const Pose& a, const Pose& b) {
  double best = M_PI;
  for (const auto& s : kBoxSymmetries) {
    Pose bs = b;
    bs.orientation = b.orientation * s;
    best = std::min(best, rotation_angle(a, bs));
  }
  return best;
}

Pose closest_symmetric(const Pose& estimate, const Pose& reference, Symmetry symmetry, const Pose& frame) {
  return closest_symmetric(estimate * frame, reference * frame, symmetry) * frame.inverse();
}

double symmetric_rotation_angle(const Pose& a, const Pose& b, Symmetry symmetry, const Pose& frame) {
  return symmetric_rotation_angle(a * frame, b * frame, symmetry);
}

double symmetric_translation_distance(const Pose& a, const Pose& b, Symmetry symmetry, const Pose& frame) {
  return translation_distance(closest_symmetric(a, b, symmetry, frame), b);
}

Plane Plane::facing(const Eigen::Vector3d& viewpoint) const {
  if (signed_distance(viewpoint) >= 0.0) return *this;
  return Plane{-normal, -d};
}

Pose sensor_in_environment(const Plane& floor_in_sensor, const std::optional<Eigen::Vector3d>& origin_in_sensor) {
  MMT_THROW_UNLESS(std::abs(floor_in_sensor.normal.norm() - 1.0) < 1e-6, "floor plane normal must be unit length");
  const Plane floor = floor_in_sensor.facing(Eigen::Vector3d::Zero());
  const Eigen::Vector3d z = floor.normal;
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z) * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(z) * z;  // looking straight down x
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);

  Eigen::Vector3d origin;
  if (origin_in_sensor) {
    origin = *origin_in_sensor - floor.signed_distance(*origin_in_sensor) * z;
  } else if (z.z() < -1e-3) {  // the optical axis points down into the floor
    origin = Eigen::Vector3d::UnitZ() * (-floor.d / z.z());
  } else {
    origin = -floor.d * z;
  }

  Eigen::Matrix3d r_env_sensor;
  r_env_sensor.row(0) = x.transpose();
  r_env_sensor.row(1) = y.transpose();
  r_env_sensor.row(2) = z.transpose();
  Pose p;
  p.orientation = Eigen::Quaterniond(r_env_sensor).normalized();
  p.position = -(r_env_sensor * origin);
  return p;
}

Eigen::Quaterniond so3_exp(const Eigen::Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, v / a));
}

Eigen::Vector3d so3_log(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = q_in.w() < 0 ? Eigen::Quaterniond(-q_in.coeffs()) : q_in;
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return q.vec() * (2.0 * std::atan2(s, q.w()) / s);
}

double signed_box_distance(const Eigen::Vector3d& p_box, const Eigen::Vector3d& half) {
  const Eigen::Vector3d q = p_box.cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

Symmetry parse_symmetry(const std::string& name) {
  if (name == "none") return Symmetry::None;
  if (name == "box") return Symmetry::Box;
  if (name == "axial") return Symmetry::Axial;
  throw ConfigError("unknown symmetry '" + name + "'; use none|box|axial");
}

const char* symmetry_name(Symmetry s) {
  switch (s) {
    case Symmetry::None: return "none";
    case Symmetry::Box: return "box";
    case Symmetry::Axial: return "axial";
  }
  return "?";
}

double symmetric_rotation_angle(const Pose& a, const Pose& b, Symmetry symmetry) {
  switch (symmetry) {
    case Symmetry::None: return rotation_angle(a, b);
    case Symmetry::Box: return box_rotation_angle(a, b);
    case Symmetry::Axial: {
      const Eigen::Vector3d za = a.orientation * Eigen::Vector3d::UnitZ(), zb = b.orientation * Eigen::Vector3d::UnitZ();
      return std::acos(std::clamp(std::abs(za.dot(zb)), 0.0, 1.0));
    }
  }
  return rotation_angle(a, b);
}

Pose closest_symmetric(const Pose& estimate, const Pose& reference, Symmetry symmetry) {
  if (symmetry == Symmetry::None) return estimate;
  if (symmetry == Symmetry::Axial) {
    // Every orientation with the same axis (as a line) is the same pose: the closest to the reference is the
    // reference turned by the least rotation that takes its axis onto the estimate's.
    const Eigen::Vector3d zr = reference.orientation * Eigen::Vector3d::UnitZ();
    Eigen::Vector3d ze = estimate.orientation * Eigen::Vector3d::UnitZ();
    if (ze.dot(zr) < 0) ze = -ze;
    Pose out = estimate;
    out.orientation = (Eigen::Quaterniond::FromTwoVectors(zr, ze) * reference.orientation).normalized();
    return out;
  }
  Pose best = estimate;
  double best_angle = 1e9;
  for (const auto& s : kBoxSymmetries) {
    Pose c = estimate;
    c.orientation = estimate.orientation * s;
    const double a = rotation_angle(c, reference);
    if (a < best_angle) {
      best_angle = a;
      best = c;
    }
  }
  return best;
}

}  // namespace mmt
