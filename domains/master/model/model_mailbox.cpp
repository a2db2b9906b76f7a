#include "domains/master/model/model_mailbox.hpp"

namespace mmt::master {

PoseSample PoseSample::from(const Pose& p, const Eigen::Vector3d& v, const Eigen::Vector3d& w, Nanos capture_ns,
                            std::uint64_t seq) {
  PoseSample s;
  s.position = {p.position.x(), p.position.y(), p.position.z()};
  s.orientation = {p.orientation.w(), p.orientation.x(), p.orientation.y(), p.orientation.z()};
  s.linear_velocity = {v.x(), v.y(), v.z()};
  s.angular_velocity = {w.x(), w.y(), w.z()};
  s.capture_ns = capture_ns;
  s.seq = seq;
  return s;
}

Pose PoseSample::pose() const {
  Pose p;
  p.position = {position[0], position[1], position[2]};
  p.orientation = Eigen::Quaterniond(orientation[0], orientation[1], orientation[2], orientation[3]).normalized();
  return p;
}

std::optional<int> ModelMailbox::slot_of(std::uint32_t object_id) const {
  const int n = count_.load(std::memory_order_acquire);
  for (int i = 0; i < n; ++i)
    if (ids_[static_cast<std::size_t>(i)] == object_id) return i;
  return std::nullopt;
}

std::optional<int> ModelMailbox::add_object(std::uint32_t object_id, std::unique_ptr<PreparedBody> body,
                                            const std::array<double, 3>& box_size, Symmetry symmetry,
                                            const DrawnShape& drawn, const Pose& symmetry_frame) {
  const int slot = count_.load(std::memory_order_relaxed);
  if (slot >= kMaxObjects) return std::nullopt;
  ids_[static_cast<std::size_t>(slot)] = object_id;
  sizes_[static_cast<std::size_t>(slot)] = box_size;
  symmetries_[static_cast<std::size_t>(slot)] = symmetry;
  symmetry_frames_[static_cast<std::size_t>(slot)] = symmetry_frame;
  drawn_[static_cast<std::size_t>(slot)] = drawn;
  if (!new_bodies_.push(NewBody{slot, std::move(body)})) return std::nullopt;
  count_.store(slot + 1, std::memory_order_release);
  return slot;
}

}  // namespace mmt::master
