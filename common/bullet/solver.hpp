#pragma once
// The contact solver both Bullet worlds use (the master's local model and the controlled side's remote world), so
// that the model's bodies slide, stick and turn as the remote ones do. Header-only: it includes Bullet, so only
// those two libraries' sources include it.
#include <BulletDynamics/ConstraintSolver/btContactSolverInfo.h>
#include <BulletDynamics/ConstraintSolver/btSequentialImpulseConstraintSolver.h>

#include <algorithm>
#include <cmath>

namespace mmt::bullet {

//! Coulomb friction that holds: Bullet's default velocity-level friction lets a box creep under a steady push below
//! μ·m·g (measured 6 mm/s at 0.8 μ·m·g). Two friction directions with cached directions and a converged solver keep
//! it stuck (RemoteWorld.BoxSticksBelowAndSlidesAboveCoulombFriction, PhysicsWorldDynamics.APushBeyondFriction…).
inline void use_holding_friction(btContactSolverInfo& solver) {
  solver.m_numIterations = 50;
  solver.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_ENABLE_FRICTION_DIRECTION_CACHING;
}

//! Bullet's sequential-impulse solver with Coulomb's friction cone for sliding contacts. Bullet bounds each of a
//! contact's two friction directions by μ·N on its own (a pyramid): a box sliding along x keeps a full μ·N across
//! the slide at every floor contact, which resists any turn up to μ·m·g times the box's half length, so a push
//! 3 cm off the middle of a 21 cm box never yaws it (0.3°; a real box turns). Here a contact that slides at
//! `v` (relative, in the contact plane) bounds direction i by μ·N·|v_i|/|v| — the cone's force −μ·N·v/|v| —
//! blended in between kStickMps and kSlideMps so that a sticking contact keeps the pyramid's holding friction.
//! The bounds are set once per step, from the velocities before it (the next step follows the turn).
class ConeFrictionSolver : public btSequentialImpulseConstraintSolver {
 public:
  static constexpr btScalar kStickMps = 0.001;  //!< below this slip speed a contact holds (pyramid), m/s
  static constexpr btScalar kSlideMps = 0.005;  //!< above it the cone bounds the friction, m/s

 protected:
  btScalar solveGroupCacheFriendlySetup(btCollisionObject** bodies, int num_bodies, btPersistentManifold** manifolds,
                                        int num_manifolds, btTypedConstraint** constraints, int num_constraints,
                                        const btContactSolverInfo& info, btIDebugDraw* debug) override {
    const btScalar r = btSequentialImpulseConstraintSolver::solveGroupCacheFriendlySetup(
        bodies, num_bodies, manifolds, num_manifolds, constraints, num_constraints, info, debug);
    if (info.m_solverMode & SOLVER_USE_2_FRICTION_DIRECTIONS) bound_sliding_friction();
    return r;
  }

 private:
  // The contact point's relative velocity along a friction row's direction (B's point against A's, as the row sees).
  btScalar slip(const btSolverConstraint& row) const {
    const btSolverBody& a = m_tmpSolverBodyPool[row.m_solverBodyIdA];
    const btSolverBody& b = m_tmpSolverBodyPool[row.m_solverBodyIdB];
    return row.m_contactNormal1.dot(a.m_linearVelocity) + row.m_relpos1CrossNormal.dot(a.m_angularVelocity) +
           row.m_contactNormal2.dot(b.m_linearVelocity) + row.m_relpos2CrossNormal.dot(b.m_angularVelocity);
  }

  // A contact's two friction rows are consecutive and share m_frictionIndex (its normal row).
  void bound_sliding_friction() {
    btConstraintArray& rows = m_tmpSolverContactFrictionConstraintPool;
    for (int i = 0; i + 1 < rows.size(); ++i) {
      btSolverConstraint& d1 = rows[i];
      btSolverConstraint& d2 = rows[i + 1];
      if (d1.m_frictionIndex != d2.m_frictionIndex) continue;
      const btScalar v1 = slip(d1), v2 = slip(d2);
      const btScalar v = std::sqrt(v1 * v1 + v2 * v2);
      const btScalar w = std::clamp((v - kStickMps) / (kSlideMps - kStickMps), btScalar(0), btScalar(1));
      if (w > 0) {
        d1.m_friction *= (1 - w) + w * std::abs(v1) / v;
        d2.m_friction *= (1 - w) + w * std::abs(v2) / v;
      }
      ++i;
    }
  }
};

}  // namespace mmt::bullet
