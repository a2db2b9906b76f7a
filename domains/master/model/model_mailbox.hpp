#pragma once
// The hand-off between the master's network thread (DDS) and its haptic thread, lock-free both ways:
//  - new bodies: the network thread builds a Bullet body off the real-time path and queues it (SpscRing);
//  - per object slot, four SeqLocks: the latest tracked pose (network → haptic), the local model's pose
//    (haptic → telemetry), learned mass and friction (network → haptic) and where the slave met its face
//    (telemetry → haptic). Ground truth never enters this mailbox: the telemetry thread keeps it (--evaluate).
// Slots are handed out in discovery order by the network thread, which alone owns the object-id → slot map.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "common/geometry.hpp"
#include "common/lockfree.hpp"
#include "common/time.hpp"
#include "domains/master/model/physics_world.hpp"

namespace mmt::master {

//! A pose sample as plain data (SeqLock needs trivially copyable types; Eigen's are not formally so).
struct PoseSample {
  std::array<double, 3> position{};
  std::array<double, 4> orientation{1, 0, 0, 0};  //!< w, x, y, z
  std::array<double, 3> linear_velocity{};
  std::array<double, 3> angular_velocity{};
  Nanos capture_ns = 0;
  std::uint64_t seq = 0;
  float quality = 1.0f;  //!< the tracker's confidence in [0, 1]; below HapticLoop::kMinQuality the object is lost

  static PoseSample from(const Pose& p, const Eigen::Vector3d& v = Eigen::Vector3d::Zero(),
                         const Eigen::Vector3d& w = Eigen::Vector3d::Zero(), Nanos capture_ns = 0,
                         std::uint64_t seq = 0);
  Pose pose() const;
  Eigen::Vector3d velocity() const { return {linear_velocity[0], linear_velocity[1], linear_velocity[2]}; }
  Eigen::Vector3d spin() const { return {angular_velocity[0], angular_velocity[1], angular_velocity[2]}; }
};

//! Where the slave met a body's face (telemetry → haptic): `offset_m` along the outward `normal` (environment
//! frame) from where the model had that face at `model_ns` (the stamp of the haptic tick whose command the slave
//! executed). The slave's touch places a face to a fraction of a millimetre, far better than the tracker.
struct FaceSample {
  std::array<double, 3> normal{};
  double offset_m = 0.0;
  Nanos model_ns = 0;
};

//! Learned mass and friction of a body (network → haptic), and the descriptor revision that carried them.
struct BodyParameters {
  double mass_kg = 0.0;
  double friction = 0.0;
  std::uint32_t revision = 0;
};

//! How a view draws a body: the bounding boxes of its convex parts in the object frame (an L bracket as its two
//! arms, a can as its box), or, with no parts, the box of its size centred on its pose.
struct DrawnShape {
  static constexpr int kMaxParts = 16;
  int parts = 0;
  std::array<std::array<double, 3>, kMaxParts> centre{}, size{};
};

struct NewBody {
  int slot = -1;
  std::unique_ptr<PreparedBody> body;
};

class ModelMailbox {
 public:
  static constexpr int kMaxObjects = 64;

  // --- network thread ---
  //! The slot of a known object, or nothing.
  std::optional<int> slot_of(std::uint32_t object_id) const;
  //! Registers a new object and queues its body for the haptic thread; nothing when the table is full.
  //! `box_size` (full edges, m) and `drawn` are only for readers that draw the model (mmt-master --view).
  //! `symmetry`: what of its pose the evaluation leaves out, and which of the tracker's poses the haptic loop
  //! takes as the same (about `symmetry_frame`, in the object frame: a mesh's centre and principal axes).
  std::optional<int> add_object(std::uint32_t object_id, std::unique_ptr<PreparedBody> body,
                                const std::array<double, 3>& box_size = {}, Symmetry symmetry = Symmetry::Box,
                                const DrawnShape& drawn = {}, const Pose& symmetry_frame = Pose{});

  // --- haptic thread ---
  std::optional<NewBody> take_new_body() { return new_bodies_.pop(); }

  // --- any thread ---
  int object_count() const { return count_.load(std::memory_order_acquire); }
  std::uint32_t object_id(int slot) const { return ids_[static_cast<std::size_t>(slot)]; }
  const std::array<double, 3>& box_size(int slot) const { return sizes_[static_cast<std::size_t>(slot)]; }
  Symmetry symmetry(int slot) const { return symmetries_[static_cast<std::size_t>(slot)]; }
  const Pose& symmetry_frame(int slot) const { return symmetry_frames_[static_cast<std::size_t>(slot)]; }
  const DrawnShape& drawn(int slot) const { return drawn_[static_cast<std::size_t>(slot)]; }
  SeqLock<PoseSample>& target(int slot) { return target_[static_cast<std::size_t>(slot)]; }
  SeqLock<PoseSample>& model(int slot) { return model_[static_cast<std::size_t>(slot)]; }
  const SeqLock<PoseSample>& target(int slot) const { return target_[static_cast<std::size_t>(slot)]; }
  const SeqLock<PoseSample>& model(int slot) const { return model_[static_cast<std::size_t>(slot)]; }
  SeqLock<BodyParameters>& parameters(int slot) { return parameters_[static_cast<std::size_t>(slot)]; }
  SeqLock<FaceSample>& face(int slot) { return face_[static_cast<std::size_t>(slot)]; }

 private:
  std::array<std::uint32_t, kMaxObjects> ids_{};
  std::array<std::array<double, 3>, kMaxObjects> sizes_{};
  std::array<Symmetry, kMaxObjects> symmetries_{};
  std::array<Pose, kMaxObjects> symmetry_frames_{};
  std::array<DrawnShape, kMaxObjects> drawn_{};
  std::atomic<int> count_{0};
  SpscRing<NewBody, kMaxObjects> new_bodies_;
  std::array<SeqLock<PoseSample>, kMaxObjects> target_;
  std::array<SeqLock<PoseSample>, kMaxObjects> model_;
  std::array<SeqLock<BodyParameters>, kMaxObjects> parameters_;
  std::array<SeqLock<FaceSample>, kMaxObjects> face_;
};

}  // namespace mmt::master
