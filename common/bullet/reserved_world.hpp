#pragma once
// A Bullet world whose containers are sized before the first step, for both worlds (the master's local model on
// the haptic thread, the controlled side's remote world on the slave's 1 kHz tick): a body pushed some centimetres,
// a box tipping onto an edge or a second body touching must not grow a container on a real-time thread. Sized for
// `collision_objects` objects (a compound counts each of its parts) and kContacts contact points.
// Header-only: it includes Bullet, so only those two libraries' sources include it.
#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <BulletDynamics/Dynamics/btDiscreteDynamicsWorld.h>

#include "common/bullet/solver.hpp"

namespace mmt::bullet {

//! The solver's pools: room for kContacts contact points, two friction directions each.
class ReservingSolver final : public ConeFrictionSolver {
 public:
  static constexpr int kContacts = 1024;
  void reserve(int collision_objects) {
    m_tmpSolverBodyPool.reserve(collision_objects + 2);
    m_tmpSolverContactConstraintPool.reserve(kContacts);
    m_tmpSolverContactFrictionConstraintPool.reserve(2 * kContacts);
    m_tmpSolverContactRollingFrictionConstraintPool.reserve(2 * kContacts);
    m_orderTmpConstraintPool.reserve(kContacts);
    m_orderFrictionConstraintPool.reserve(2 * kContacts);
  }
};

//! The world's body arrays and its island manager's union-find (exposed: they are protected in Bullet).
class ReservingWorld final : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  void reserve(int collision_objects) {
    m_nonStaticRigidBodies.reserve(collision_objects);
    m_collisionObjects.reserve(collision_objects + 1);
    getSimulationIslandManager()->getUnionFind().allocate(collision_objects + 2);
  }
};

//! Bullet sizes each broadphase tree's traversal stack on the first pair test after a body left its padded AABB
//! (a body pushed some centimetres): sized here, with room to double.
inline void reserve_broadphase(btDbvtBroadphase& broadphase) {
  for (btDbvt& tree : broadphase.m_sets) {
    tree.m_stkStack.reserve(4 * btDbvt::DOUBLE_STACKSIZE);
    tree.m_stkStack.resize(btDbvt::DOUBLE_STACKSIZE);
  }
}

}  // namespace mmt::bullet
