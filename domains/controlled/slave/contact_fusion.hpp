#pragma once
// ContactFusion: while the slave's tool touches a tracked box, it tells where that box's surface is — along the
// contact normal far more precisely than the depth camera (Kinect noise at 1 m is millimetres; a robot's
// kinematics are sub-millimetre). The offset between the tracked pose and the touched surface is learned along
// the contact normal and added to the published pose; once the contact ends it fades (fade_s), so the tracker
// alone rules again. This is the MMT loop's geometric correction from the slave (Mitra & Niemeyer 2008) done
// where both measurements are local. It reads no truth: only the slave's own position and force sensor.
// Pure computation; one instance per tracked object.
#include <Eigen/Core>
#include <cstdint>

#include "common/geometry.hpp"
#include "common/time.hpp"

namespace mmt::controlled {

struct ContactFusionConfig {
  double gain = 0.3;           //!< fraction of the surface residual taken per frame in contact, (0, 1]
  double min_force_n = 0.2;    //!< a touch below this is not trusted (sensor noise), N
  double max_offset_m = 0.01;  //!< the offset never exceeds this: a wrong contact cannot drag the model far
  double fade_s = 1.5;         //!< time constant of the fade after the contact ends, s
};

class ContactFusion {
 public:
  explicit ContactFusion(const ContactFusionConfig& config = {}) : config_(config) {}
  //! One frame: the tool (centre `tool_m`, sensed force on it `force_n`, touching object `touching`, radius
  //! `radius_m`, all environment frame) against object `id`'s tracked pose (box of full edges `size_m` at
  //! `box_in_object` in the object's frame: a mesh's principal box, wherever its origin is and however turned).
  //! Returns the offset to add to the tracked position, m.
  Eigen::Vector3d update(const Eigen::Vector3d& tool_m, const Eigen::Vector3d& force_n, int touching,
                         std::uint32_t id, const Pose& tracked, const Eigen::Vector3d& size_m, double radius_m,
                         Nanos stamp_ns, const Pose& box_in_object = Pose{});
  const Eigen::Vector3d& offset() const { return offset_; }
  //! A touch this fusion trusts: the tool's sensed force above min_force_n.
  bool trusts(const Eigen::Vector3d& force_n) const { return force_n.norm() > config_.min_force_n; }
  std::uint64_t contact_frames() const { return contact_frames_; }

 private:
  ContactFusionConfig config_;
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  Nanos last_ns_ = 0;
  std::uint64_t contact_frames_ = 0;
};

}  // namespace mmt::controlled
