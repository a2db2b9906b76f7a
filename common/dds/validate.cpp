#include "common/dds/validate.hpp"

#include <cmath>

namespace mmt::dds {

bool finite(const mmt::msg::Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

double norm(const mmt::msg::Vec3& v) { return std::sqrt(v.x() * v.x() + v.y() * v.y() + v.z() * v.z()); }

bool unit(const mmt::msg::Quat& q) {
  const double n2 = q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z();
  return std::isfinite(n2) && std::abs(n2 - 1.0) < limits::kUnitTolerance;
}

namespace {
bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

bool within(const mmt::msg::Vec3& v, double bound) { return finite(v) && norm(v) <= bound; }

// The fields a hand, a tool and their forces share: a stamp, positions in the scene, a force, a contact id.
const char* check_tool_sample(long long stamp_ns, const mmt::msg::Vec3& a, const mmt::msg::Vec3& b,
                              const mmt::msg::Vec3& force, long contact_id) {
  if (stamp_ns <= 0) return "stamp not positive";
  if (!within(a, limits::kMaxPositionM) || !within(b, limits::kMaxPositionM)) return "position not finite or absurd";
  if (!within(force, limits::kMaxForceN)) return "force not finite or above 1000 N";
  if (contact_id < -1) return "contact id below -1";
  return nullptr;
}

const char* check_transform(const mmt::msg::Transform& t) {
  if (!finite(t.position()) || norm(t.position()) > limits::kMaxPositionM) return "position not finite or absurd";
  if (!unit(t.orientation())) return "orientation not a unit quaternion";
  return nullptr;
}
}  // namespace

const char* check(const mmt::msg::SceneInfo& s) {
  const auto& n = s.floor_in_sensor().normal();
  if (!finite(n) || std::abs(norm(n) - 1.0) > 0.01 || !std::isfinite(s.floor_in_sensor().d()))
    return "floor plane not a unit normal";
  if (const char* why = check_transform(s.sensor_in_environment())) return why;
  if (!in(s.pose_rate_hz(), 0.0, 10000.0)) return "pose rate not in [0, 10000] Hz";
  return nullptr;
}

const char* check(const mmt::msg::ObjectDescriptor& d) {
  if (d.object_id() < 1 || d.object_id() > limits::kMaxObjectId) return "object id not in [1, 2^31-1] (0 is the floor)";
  if (d.shape() != mmt::msg::SHAPE_BOX && d.shape() != mmt::msg::SHAPE_CONVEX_HULL &&
      d.shape() != mmt::msg::SHAPE_COMPOUND)
    return "unknown shape";
  if (d.symmetry() != mmt::msg::SYMMETRY_NONE && d.symmetry() != mmt::msg::SYMMETRY_BOX &&
      d.symmetry() != mmt::msg::SYMMETRY_AXIAL)
    return "unknown symmetry";
  const auto& e = d.box_size();
  if (!in(e.x(), limits::kMinEdgeM, limits::kMaxEdgeM) || !in(e.y(), limits::kMinEdgeM, limits::kMaxEdgeM) ||
      !in(e.z(), limits::kMinEdgeM, limits::kMaxEdgeM))
    return "box edges not in [2 mm, 10 m]";
  if (d.shape() == mmt::msg::SHAPE_BOX && !d.hull_points().empty()) return "a box with hull points";
  if (d.shape() == mmt::msg::SHAPE_CONVEX_HULL && d.hull_points().size() < 4) return "a hull with fewer than 4 points";
  if (d.shape() != mmt::msg::SHAPE_COMPOUND && !d.part_sizes().empty()) return "part sizes on a shape without parts";
  if (d.shape() == mmt::msg::SHAPE_COMPOUND) {
    if (d.part_sizes().size() < 2) return "a compound with fewer than 2 parts";
    std::size_t total = 0;
    for (const auto n : d.part_sizes()) {
      if (n < 4) return "a compound part with fewer than 4 points";
      total += n;
    }
    if (total != d.hull_points().size()) return "compound part sizes do not add up to the hull points";
  }
  for (const auto& p : d.hull_points())
    if (!finite(p) || norm(p) > limits::kMaxEdgeM) return "hull point not finite or absurd";
  if (!(d.mass() > 0.0) || !in(d.mass(), 0.0, limits::kMaxMassKg)) return "mass not in (0, 1000] kg";
  if (!in(d.friction(), 0.0, limits::kMaxFriction)) return "friction not in [0, 10]";
  if (!in(d.restitution(), 0.0, 1.0)) return "restitution not in [0, 1]";
  const auto& q = d.symmetry_frame().orientation();
  const bool unset = q.w() == 0 && q.x() == 0 && q.y() == 0 && q.z() == 0;  // an older writer's: the identity
  if (!unset)
    if (const char* why = check_transform(d.symmetry_frame())) return why;
  return check_transform(d.initial_pose());
}

const char* check(const mmt::msg::ObjectPose& p) {
  if (p.object_id() < 1 || p.object_id() > limits::kMaxObjectId) return "object id not in [1, 2^31-1]";
  if (const char* why = check_transform(p.pose())) return why;
  if (!finite(p.linear_velocity()) || norm(p.linear_velocity()) > limits::kMaxSpeedMPerS)
    return "linear velocity not finite or above 20 m/s";
  if (!finite(p.angular_velocity()) || norm(p.angular_velocity()) > limits::kMaxSpinRadPerS)
    return "angular velocity not finite or above 100 rad/s";
  if (p.capture_stamp_ns() <= 0 || p.publish_stamp_ns() < 0) return "stamp not positive";
  if (!in(p.quality(), 0.0, 1.0)) return "quality not in [0, 1]";
  return nullptr;
}

const char* check(const mmt::msg::OperatorState& o) {
  return check_tool_sample(o.stamp_ns(), o.device_position(), o.proxy_position(), o.force(), o.contact_object_id());
}

const char* check(const mmt::msg::NodeStatus& s) {
  if (s.node().size() == 0) return "no node name";
  if (s.health() != mmt::msg::HEALTH_OK && s.health() != mmt::msg::HEALTH_DEGRADED &&
      s.health() != mmt::msg::HEALTH_FAULT)
    return "unknown health level";
  if (!in(s.uptime_s(), 0.0, 1e9) || !in(s.loop_rate_hz(), 0.0, 1e6)) return "uptime or rate not finite";
  return nullptr;
}

const char* check(const mmt::msg::SlaveState& s) {
  return check_tool_sample(s.stamp_ns(), s.commanded_position(), s.tool_position(), s.contact_force(),
                           s.contact_object_id());
}

}  // namespace mmt::dds
