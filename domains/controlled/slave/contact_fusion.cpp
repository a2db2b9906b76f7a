#include "domains/controlled/slave/contact_fusion.hpp"

#include <cmath>

namespace mmt::controlled {

Eigen::Vector3d ContactFusion::update(const Eigen::Vector3d& tool_m, const Eigen::Vector3d& force_n, int touching,
                                      std::uint32_t id, const Pose& tracked, const Eigen::Vector3d& size_m,
                                      double radius_m, Nanos stamp_ns, const Pose& box_in_object) {
  const double dt = last_ns_ > 0 && stamp_ns > last_ns_ ? to_seconds(stamp_ns - last_ns_) : 0.0;
  last_ns_ = stamp_ns;
  const double f = force_n.norm();
  if (touching != static_cast<int>(id) || !(f > config_.min_force_n) || !tool_m.allFinite()) {
    offset_ *= std::exp(-dt / config_.fade_s);
    return offset_;
  }
  // The sensed force pushes the tool away from the surface: its direction is the surface normal at the contact.
  const Eigen::Vector3d n = force_n / f;
  const Eigen::Vector3d touched = tool_m - radius_m * n;  // on the true surface
  Pose corrected = tracked;
  corrected.position += offset_;
  const double d = signed_box_distance((corrected * box_in_object).inverse() * touched, 0.5 * size_m);
  offset_ += config_.gain * d * n;  // d > 0: the true face is d further toward the tool than the estimate's
  if (offset_.norm() > config_.max_offset_m) offset_ *= config_.max_offset_m / offset_.norm();
  ++contact_frames_;
  return offset_;
}

}  // namespace mmt::controlled
