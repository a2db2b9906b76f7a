#pragma once
// The contact solver both Bullet worlds use (the master's local model and the controlled side's remote world), so
// that the model's bodies slide and stick as the remote ones do. Header-only: it includes Bullet, so only those two
// libraries' sources include it.
#include <BulletDynamics/ConstraintSolver/btContactSolverInfo.h>

namespace mmt::bullet {

//! Coulomb friction that holds: Bullet's default velocity-level friction lets a box creep under a steady push below
//! μ·m·g (measured 6 mm/s at 0.8 μ·m·g). Two friction directions with cached directions and a converged solver keep
//! it stuck (RemoteWorld.BoxSticksBelowAndSlidesAboveCoulombFriction, PhysicsWorldDynamics.APushBeyondFriction…).
inline void use_holding_friction(btContactSolverInfo& solver) {
  solver.m_numIterations = 50;
  solver.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_ENABLE_FRICTION_DIRECTION_CACHING;
}

}  // namespace mmt::bullet
