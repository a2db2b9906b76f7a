#include "domains/master/node/network_input.hpp"

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "common/dds/convert.hpp"
#include "common/dds/validate.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/time.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/model/physics_world.hpp"

namespace mmt::master {
namespace {

// The bounding box of one convex part, for the view (--view draws a compound as its parts' boxes).
void draw_part(DrawnShape& drawn, const std::vector<Eigen::Vector3d>& points) {
  if (drawn.parts >= DrawnShape::kMaxParts) return;
  Eigen::AlignedBox3d b;
  for (const auto& p : points) b.extend(p);
  const auto k = static_cast<std::size_t>(drawn.parts++);
  drawn.centre[k] = {b.center().x(), b.center().y(), b.center().z()};
  drawn.size[k] = {b.sizes().x(), b.sizes().y(), b.sizes().z()};
}

// The body a descriptor dds::check() accepted describes (a box, a hull, or a compound of convex parts), and what
// the view draws of it. Throws ConfigError where the physics refuses the shape.
std::unique_ptr<PreparedBody> prepare_body(const mmt::msg::ObjectDescriptor& d, DrawnShape& drawn) {
  const Pose initial = dds::from_wire(d.initial_pose());
  const std::vector<std::vector<Eigen::Vector3d>> parts = dds::parts_from_wire(d);
  if (parts.empty())
    return PhysicsWorld::prepare_box(d.object_id(), dds::from_wire(d.box_size()), d.mass(), d.friction(),
                                     d.restitution(), initial);
  for (const auto& part : parts) draw_part(drawn, part);
  if (parts.size() == 1)
    return PhysicsWorld::prepare_hull(d.object_id(), parts[0], d.mass(), d.friction(), d.restitution(), initial);
  return PhysicsWorld::prepare_compound(d.object_id(), parts, d.mass(), d.friction(), d.restitution(), initial);
}

}  // namespace

void NetworkInput::on_scene(const mmt::msg::SceneInfo& scene) {
  if (const char* why = dds::check(scene)) {
    if (++counters_.scenes_rejected == 1) log::warn("scene rejected: %s", why);
    return;
  }
  if (!counters_.scene_received.exchange(true))
    log::info("scene from %s (run %s)", scene.source().c_str(), scene.run_id().c_str());
}

void NetworkInput::on_object(const mmt::msg::ObjectDescriptor& d) {
  ++counters_.objects_received;
  if (const auto slot = mailbox_.slot_of(d.object_id())) {
    if (d.model_revision() > revision_[static_cast<std::size_t>(*slot)]) on_update(*slot, d);
    return;  // else a repeat (e.g. after a reconnect): already modelled
  }
  const char* why = dds::check(d);
  if (why) return reject_object(d, why);
  const Eigen::Vector3d size = dds::from_wire(d.box_size());
  std::unique_ptr<PreparedBody> body;
  DrawnShape drawn;
  try {  // the checks above mirror prepare_box's and prepare_hull's; this is the backstop, off the haptic thread
    body = prepare_body(d, drawn);
  } catch (const ConfigError& e) {
    return reject_object(d, e.what());
  }
  const Symmetry symmetry = dds::from_wire(d.symmetry());
  const auto slot =
      mailbox_.add_object(d.object_id(), std::move(body), {size.x(), size.y(), size.z()}, symmetry, drawn,
                          dds::symmetry_frame_from_wire(d.symmetry_frame()));
  if (!slot) return reject_object(d, "the model is full");
  revision_[static_cast<std::size_t>(*slot)] = d.model_revision();  // a late joiner starts with the latest
  shape_[static_cast<std::size_t>(*slot)] = static_cast<int>(d.shape());
  if (aim_found_ && d.name() == aim_name_) aim_found_(d.object_id());
  const std::string source = d.initial_pose_source().to_string();
  (source == "truth" ? counters_.truth_start : counters_.detected_start) = true;
  const std::string shape = d.shape() == mmt::msg::SHAPE_CONVEX_HULL ? "convex hull in"
                            : d.shape() == mmt::msg::SHAPE_COMPOUND
                                ? std::to_string(d.part_sizes().size()) + " convex parts in"
                                : "box";
  log::info("discovered object %u '%s' (%s %.3f x %.3f x %.3f m, %.2f kg, first pose from %s)", d.object_id(),
            d.name().c_str(), shape.c_str(), size.x(), size.y(), size.z(), d.mass(),
            source.empty() ? "?" : source.c_str());
}

void NetworkInput::on_pose(const mmt::msg::ObjectPose& s, bool truth) {
  if (truth && truth_board_ == nullptr) return;  // not evaluating: the truth has no use here
  (truth ? counters_.truth_received : counters_.poses_received)++;
  if (dds::check(s) != nullptr) {
    (truth ? counters_.truth_rejected : counters_.poses_rejected)++;
    return;  // before the gate: an invalid sample never advances a stream
  }
  const auto slot = mailbox_.slot_of(s.object_id());
  if (!slot) {
    if (!truth) ++counters_.poses_unknown_object;
    return;
  }
  PoseGate& gate = truth ? truth_gate_ : pose_gate_;
  switch (gate.check(s.object_id(), s.frame_seq(), s.capture_stamp_ns(), wall_now_ns())) {
    case PoseGate::Verdict::kAccept: break;
    case PoseGate::Verdict::kRestart: ++counters_.pose_stream_restarts; break;
    case PoseGate::Verdict::kDuplicate: ++counters_.poses_duplicate; return;
    case PoseGate::Verdict::kOutOfOrder: ++counters_.poses_out_of_order; return;
    case PoseGate::Verdict::kBadStamp: ++counters_.poses_bad_stamp; return;
  }
  auto sample = PoseSample::from(dds::from_wire(s.pose()), dds::from_wire(s.linear_velocity()),
                                 dds::from_wire(s.angular_velocity()), s.capture_stamp_ns(), s.frame_seq());
  sample.quality = s.quality();
  if (truth) {
    truth_board_->slot(*slot).store(sample);
    return;
  }
  if (sample.quality < HapticLoop::kMinQuality) ++counters_.poses_lost;
  mailbox_.target(*slot).store(sample);
}


// A learned update: only mass and friction may change; the body keeps its shape and its pose.
void NetworkInput::on_update(int slot, const mmt::msg::ObjectDescriptor& d) {
  const char* why = dds::check(d);
  const std::array<double, 3>& had = mailbox_.box_size(slot);
  if (!why && (static_cast<int>(d.shape()) != shape_[static_cast<std::size_t>(slot)] ||
               std::abs(d.box_size().x() - had[0]) > 1e-9 ||
               std::abs(d.box_size().y() - had[1]) > 1e-9 || std::abs(d.box_size().z() - had[2]) > 1e-9))
    why = "a model update may change mass and friction only, not the shape";
  if (why) {
    if (++counters_.model_updates_rejected <= 5)
      log::warn("model update %u of object %u rejected: %s", d.model_revision(), d.object_id(), why);
    return;
  }
  revision_[static_cast<std::size_t>(slot)] = d.model_revision();
  mailbox_.parameters(slot).store({d.mass(), d.friction(), d.model_revision()});
  ++counters_.model_updates_received;
  log::info("object %u: model revision %u, friction %.3f, mass %.3f kg", d.object_id(), d.model_revision(),
            d.friction(), d.mass());
}

void NetworkInput::reject_object(const mmt::msg::ObjectDescriptor& d, const char* why) {
  // The first few are logged; a flood is only counted (the summary and mmt/status carry the count).
  if (++counters_.objects_rejected <= 5) log::warn("object %u '%s' rejected: %s", d.object_id(), d.name().c_str(), why);
}

void NetworkInput::on_slave(const mmt::msg::SlaveState& s) {
  ++counters_.slave_received;
  if (dds::check(s) != nullptr) {
    ++counters_.slave_rejected;
    return;
  }
  SlaveSample out;
  out.command_seq = s.command_seq();
  out.holding = s.holding();
  out.contact_force = {s.contact_force().x(), s.contact_force().y(), s.contact_force().z()};
  out.contact_id = s.contact_object_id();
  out.tool_position = {s.tool_position().x(), s.tool_position().y(), s.tool_position().z()};
  out.following_writer = s.following_writer();
  slave_states_.push(out);  // full: the telemetry thread fell behind; those pairs are simply not measured
}

}  // namespace mmt::master
