#pragma once
// Conversions between our geometry vocabulary (Eigen, Pose) and Bullet's, for the two Bullet facades (the
// master's local model and the controlled side's remote world). Header-only: it includes Bullet, so only those
// two libraries' sources include it (each links Bullet privately, in double precision).
#include <LinearMath/btTransform.h>

#include "common/geometry.hpp"

namespace mmt::bullet {

inline btVector3 to_bt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}
inline Eigen::Vector3d from_bt(const btVector3& v) {
  return {static_cast<double>(v.x()), static_cast<double>(v.y()), static_cast<double>(v.z())};
}
inline btTransform to_bt(const Pose& p) {
  const Eigen::Quaterniond q = p.orientation.normalized();
  return btTransform(btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()),
                                  static_cast<btScalar>(q.z()), static_cast<btScalar>(q.w())),
                     to_bt(p.position));
}
inline Pose from_bt(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Pose p;
  p.position = from_bt(t.getOrigin());
  p.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  return p;
}

}  // namespace mmt::bullet
