#include "domains/master/node/face_observer.hpp"

#include <Eigen/Core>
#include <cmath>

namespace mmt::master {

void FaceObserver::sent(const TelemetrySample& t) {
  sent_[t.tick % sent_.size()] = {t.tick, t.stamp_ns, t.proxy, t.contact_id};
}

std::optional<FaceObserver::Face> FaceObserver::on_slave_state(const SlaveSample& s) {
  if (s.holding || s.contact_id <= 0 || s.command_seq == 0) return std::nullopt;
  const Sent& k = sent_[s.command_seq % sent_.size()];
  if (k.tick != s.command_seq || k.contact_id != s.contact_id) return std::nullopt;  // not the same touch
  const Eigen::Vector3d f(s.contact_force.data());
  if (!(f.norm() >= kMinForceN)) return std::nullopt;
  const Eigen::Vector3d n = f.normalized();
  const double offset = n.dot(Eigen::Vector3d(s.tool_position.data()) - Eigen::Vector3d(k.proxy.data()));
  if (!(std::abs(offset) <= kMaxOffsetM)) return std::nullopt;
  Face face;
  face.object_id = static_cast<std::uint32_t>(s.contact_id);
  face.sample.normal = {n.x(), n.y(), n.z()};
  face.sample.offset_m = offset;
  face.sample.model_ns = k.stamp_ns;
  return face;
}

}  // namespace mmt::master
