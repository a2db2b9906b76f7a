#pragma once
// PhysicsWorld: the master's local model, a RAII facade over a Bullet btDiscreteDynamicsWorld (no Bullet type
// leaks out of this header). World = environment frame: z up, the floor is the plane z = 0, SI units throughout.
//
// Contents: a static floor (a thin box whose top face is z = 0) and up to max_bodies tracked bodies (boxes,
// convex hulls, compounds of convex parts), each a **dynamic** Bullet rigid body: mass, inertia from its shape
// (uniform density: a box's, or the union of its convex parts'), friction and restitution against the floor and the
// other bodies, solved as the remote world is (50 iterations, two cached friction directions, so a body at rest
// under a steady push below μ·m·g stays put). The tracker is the authority on where bodies are; the model
// predicts what it cannot know yet (the operator's push over the delay). Each step() per body:
//   1. mode: *dynamic* while the proxy touches it (apply_force() this tick) and until poses captured after the
//      last touch arrive (their age, plus 0.1 s): gravity, the operator's reaction force at the contact point,
//      so a surge accelerates the mass, a push off the centre line yaws it and a push high on a tall body tips
//      it. Otherwise *tracked*: weightless, moved at the tracked velocities (at most max_extrapolation_s after
//      the capture), as nothing local explains the motion of a body nobody here pushes;
//   2. correction: a delayed pose is compared with the model as it was at its capture (a 1 s history of poses,
//      less the corrections applied since), so the model's own motion carries it to the present; a first-order
//      blend removes that error (time constant correction_time_constant_s; on a dynamic body at least
//      dynamic_correction_per_lookback × the lookback, since there it closes a loop over the delay). On a dynamic body the floor holds
//      height and tilt (errors within 2 mm and 2° are left to it), and while touched the blend is slowed so that
//      the touched point moves at most contact_correction_speed_m_s: with proxy stiffness k the rendered force
//      changes by at most k·speed·step_s per tick, however large the correction. Their work on the operator is
//      summed (correction_energy_j()).
//   3. μ and m start as the descriptor's and may be replaced by learned ones (set_parameters(), ramped).
// A body whose poses stopped arriving for stale_after_s is stale(): it rests where the model left it.
//
// Contact ids, used by every query here and by GodObjectProxy:
//   kNoContact (-1) nothing was hit, kFloorContact (0) the floor, otherwise the body's object_id (>= 1).
//
// Real time: prepare_*() allocate and must run off the haptic thread; add() inserts a prepared body (Bullet's
// broadphase proxy and tree node: a few allocations, once per object, when it is discovered). step(), the
// queries and apply_force() allocate nothing after warm-up (tests count every allocation, Bullet's included).
// Errors there are values (a refused target returns false); an index out of range is a broken invariant and
// aborts.
// Not thread-safe: one thread owns the world (the queries reuse a shared sphere).
//
// Bullet is linked in double precision (Debian's libBullet*-float64, see CMakeLists.txt): in float its GJK
// mis-resolves sphere-vs-box sweeps near faces and tilts floor normals by ~1e-4 rad.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/geometry.hpp"

namespace mmt::master {

inline constexpr int kNoContact = -1;
inline constexpr int kFloorContact = 0;
//! The convex margin hulls are prepared for (prepare_hull shrinks their points by it; add() refuses a hull in a
//! world with another margin), m.
inline constexpr double kHullMarginM = 0.0005;

struct PhysicsConfig {
  double step_s = 0.001;                     //!< fixed Bullet step = the haptic period, s (> 0)
  double collision_margin_m = kHullMarginM;  //!< convex margin of every shape, m (Bullet's default is 0.04)
  double gravity = -9.81;                    //!< along z, m/s²
  double correction_time_constant_s = 0.03;  //!< time constant of the blend toward a target, s (> 0)
  //! On a dynamic body the blend's time constant is at least this many times the pose's lookback (its age plus
  //! the commands' delay), dimensionless (>= 0; 0: off). The history predicts only the model's own motion, not
  //! how its dynamics answer a correction (the proxy's spring pushes back), so there the correction is a loop
  //! closed over the delay, and a fast one surges with the operator's push (at 100 ms each way and
  //! 0.03 s the force error was 0.69 N RMS; 0.32 N with 1.2 × lookback).
  double dynamic_correction_per_lookback = 1.2;
  double contact_correction_speed_m_s = 0.1; //!< in contact: fastest correction motion of the touched point, m/s (> 0)
  double face_fresh_s = 0.1;                 //!< a face the slave met decides the error along its normal this long, s
  double contact_deadband_m = 0.001;         //!< in contact: horizontal errors within this are not corrected (the
                                             //!< tracker's noise under the tool would be felt as k·noise), m (>= 0)
  double max_extrapolation_s = 0.2;          //!< dead-reckon a target with its velocity at most this long, s (>= 0)
  double stale_after_s = 0.5;                //!< a body with no pose for this long is stale, s (> 0)
  bool pushable = true;                      //!< the operator's reaction force acts on the bodies
  double parameter_force_rate_n_per_s = 20.0; //!< a learned mass or friction enters so that μ·m·g changes by at
                                             //!< most this, N/s (> 0): 0.02 N per 1 ms step, below the JND
  double floor_friction = 1.0;               //!< the floor's factor: μ(box, floor) = the box's friction × this, >= 0
  double floor_half_extent_m = 5.0;          //!< floor is (2h × 2h × 0.1) m, top face at z = 0
  int max_bodies = 64;                       //!< capacity reserved in the constructor (>= 1)
};

//! A box built off the real-time thread by PhysicsWorld::prepare_box(), inserted later by PhysicsWorld::add().
class PreparedBody {
 public:
  ~PreparedBody();
  PreparedBody(const PreparedBody&) = delete;
  PreparedBody& operator=(const PreparedBody&) = delete;

  std::uint32_t object_id() const;

 private:
  friend class PhysicsWorld;
  struct Impl;
  explicit PreparedBody(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

//! What a sweep can skip and a constraint is held by: a whole body (part -1: the floor, a box, a hull), or one
//! convex part of a compound body (part k >= 0), so that a proxy held by one arm of a bracket still meets the
//! other.
struct Surface {
  int contact_id = kNoContact;
  int part = -1;
};

//! Result of a swept-sphere query.
struct SweepHit {
  bool hit = false;
  double fraction = 1.0;                                //!< in [0, 1] along from → to where the sphere stops
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      //!< on the surface, world, m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();    //!< unit, out of the surface toward the sphere
  int contact_id = kNoContact;
  int part = -1;                                        //!< the compound's part that was hit; -1: a convex body
};

//! Deepest overlap of a sphere with the world (depth 0 and kNoContact when it overlaps nothing).
struct Penetration {
  double depth_m = 0.0;                                 //!< > 0 when overlapping, m
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ(); //!< unit; moving the sphere by depth along it separates it
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      //!< deepest point on the surface, world, m
  int contact_id = kNoContact;
};

class PhysicsWorld {
 public:
  //! Throws ConfigError on an invalid config. Builds the floor and reserves room for max_bodies.
  explicit PhysicsWorld(const PhysicsConfig& config = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  //! Builds a box (allocates: call off the real-time thread). object_id in [1, INT32_MAX] (0 is the floor);
  //! size_m = full edge lengths, each > 0 (and > 2·margin, checked by add()); mass_kg > 0 (its weight resists
  //! pushing); friction >= 0 (against the floor: μ = friction · floor_friction, Bullet's rule); restitution in
  //! [0, 1]. Throws ConfigError.
  static std::unique_ptr<PreparedBody> prepare_box(std::uint32_t object_id, const Eigen::Vector3d& size_m,
                                                   double mass_kg, double friction, double restitution,
                                                   const Pose& initial);
  //! A convex object given by points of its hull (object frame, m; 4 to 4096, not flat); the body's size is their
  //! bounding box. The proxy meets the hull as it is (Bullet's support-mapped sweeps). Throws ConfigError.
  static std::unique_ptr<PreparedBody> prepare_hull(std::uint32_t object_id, const std::vector<Eigen::Vector3d>& points,
                                                    double mass_kg, double friction, double restitution,
                                                    const Pose& initial);
  //! Any rigid shape as convex parts, each given by points of its hull as prepare_hull takes them (2 to 16
  //! parts): a btCompoundShape, so the proxy meets each part as it is and a non-convex object's inner corner
  //! where it is. The body's size is the bounding box of all parts. Throws ConfigError.
  static std::unique_ptr<PreparedBody> prepare_compound(std::uint32_t object_id,
                                                        const std::vector<std::vector<Eigen::Vector3d>>& parts,
                                                        double mass_kg, double friction, double restitution,
                                                        const Pose& initial);
  //! Inserts a prepared body and returns its index (0, 1, … in insertion order); sets the box's margin to this
  //! world's. Throws ConfigError on a null body, a duplicate object_id, an edge <= 2·margin, or when full.
  //! Index arguments below out of range are a broken invariant: they abort.
  int add(std::unique_ptr<PreparedBody> body);
  //! Why add() would refuse this body, or nullptr when it would take it (never throws: the haptic tick asks
  //! first and counts a refusal instead of throwing on the real-time thread).
  const char* refusal(const PreparedBody* body) const noexcept;

  int body_count() const;
  int capacity() const;
  //! Index of the body with this object id, or -1.
  int find(std::uint32_t object_id) const;
  std::uint32_t object_id(int index) const;
  //! Current pose (the one Bullet collides with).
  Pose body_pose(int index) const;
  //! Full edge lengths, m.
  Eigen::Vector3d body_size(int index) const;
  //! Its centre of mass, world frame: where a mesh whose origin is off its centre is aimed at (its pose is the
  //! mesh frame's; the centre of mass and principal axes stay inside the world).
  Eigen::Vector3d body_centre(int index) const;

  //! A pose correction: from the next step() on, the body blends toward `target`, which is extrapolated by the
  //! velocities (world frame, m/s and rad/s), starting with `age_s` (capture to now, s; negative counts as 0) so
  //! a delayed pose is carried to the present. Before the first target a body stays put. A non-finite target,
  //! velocity or age is refused (returns false, nothing changes). `unobserved_axis` (world, unit; zero: none): the
  //! target says nothing of a turn about it (an axial body's spin), so that part of the error is left out.
  bool set_target(int index, const Pose& target, const Eigen::Vector3d& linear_velocity,
                  const Eigen::Vector3d& angular_velocity, double age_s = 0.0,
                  const Eigen::Vector3d& unobserved_axis = Eigen::Vector3d::Zero());
  //! Where the slave met the body's face: `offset_m` along the outward unit `normal` (world) from where the model
  //! had that face `age_s` ago (s, >= 0, within the history). For face_fresh_s from now it decides the error
  //! along that normal (a tracked pose then corrects only across it, and the contact deadband leaves it alone):
  //! the touch places the face far better than the tracker's noise. A non-finite or out-of-history sample, or a
  //! normal that is not a unit vector, is refused (false).
  bool set_face(int index, const Eigen::Vector3d& normal, double offset_m, double age_s);
  //! How far the latest step()'s correction moved the point where the proxy touches body `index` (0 when it was
  //! not touched): times the proxy stiffness, the part of this tick's force change that corrections caused.
  double correction_shift_m(int index) const;
  //! The work corrections did on the operator over the run, J: the touched surface's correction moves against
  //! the operator's force (positive: energy injected; a passive model keeps it near zero).
  double correction_energy_j() const;
  //! The operator's commands reach the slave this long after they leave (s, >= 0; a non-finite or negative value
  //! is ignored): a body the operator pushes is ahead of the remote one by it, so a pose of it captured at t is
  //! compared with the model as it was at t minus this, and it stays dynamic this much longer after a touch.
  void set_command_delay(double delay_s);
  //! Learned parameters (the slave's estimate): mass (> 0) and friction (>= 0) replace the body's along a ramp
  //! that changes its friction force by at most parameter_force_rate_n_per_s (no step in a felt push). A
  //! non-finite or out-of-range value is refused (false, nothing changes); never allocates.
  bool set_parameters(int index, double mass_kg, double friction);
  //! The parameters the push model uses now (mid-ramp: between the old and the new).
  double body_mass_kg(int index) const;
  double body_friction(int index) const;
  //! Whether the operator's push slides bodies (on once a slave executes the operator's commands).
  void set_pushable(bool pushable);
  //! The tracker lost the body: it stays where it is now (no dead reckoning, no correction), and its target
  //! keeps ageing, so it goes stale() after stale_after_s unless a good pose arrives.
  void hold(int index);
  bool has_target(int index) const;
  //! Seconds since the capture of the latest target (0 before any).
  double target_age_s(int index) const;
  //! It had targets, and none for longer than stale_after_s.
  bool stale(int index) const;
  //! Whether the solver moves it now (touched by the proxy, or by a body it moves, recently; see step()).
  bool body_dynamic(int index) const;
  //! Where a point fixed to the body with this contact id (world, m) was carried by the latest step(); the
  //! floor, kNoContact and unknown ids leave it in place.
  Eigen::Vector3d carried(int contact_id, const Eigen::Vector3d& point) const;

  //! One fixed step: dead reckoning, correction and pushing (see above), then stepSimulation(step_s, 1, step_s);
  //! a body a dynamic body touches counts as touched as recently as that one (it is pushed on, as remotely).
  //! Returns the substeps Bullet dropped this call (its unclamped count above maxSubSteps = 1).
  int step();
  std::uint64_t steps() const { return steps_; }
  std::uint64_t dropped_substeps() const { return dropped_substeps_; }
  //! The fixed substep Bullet last integrated with, s (its solver info); 0 before the first step.
  double bullet_substep_s() const;
  const PhysicsConfig& config() const { return config_; }

  //! Sphere of `radius` swept from → to (btCollisionWorld::convexSweepTest); the closest hit
  //! (ClosestConvexResultCallback). Surfaces in `ignore` are skipped (a whole body, or one part of a compound).
  //! Bullet reports a hit only
  //! when the sphere reaches a surface within the segment, but its conservative advancement stops as soon as it
  //! is within 1 mm, so `fraction` can be early by up to 1 mm of travel (0 when the sweep starts that close):
  //! the hit point is on the surface with its normal, the fraction is only conservative. GodObjectProxy
  //! therefore refines each hit on its tangent plane.
  SweepHit sweep_sphere(double radius, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                        std::span<const Surface> ignore = {}) const;
  //! Like sweep_sphere but returns every body hit (each with its own earliest fraction; a compound's parts each
  //! on their own) in `out`, closest first; returns how many were written (extra hits beyond out.size() are
  //! dropped, farthest first).
  int sweep_sphere_all(double radius, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                       std::span<const Surface> ignore, std::span<SweepHit> out) const;
  //! Deepest overlap of a sphere at `center` (btCollisionWorld::contactTest), so a proxy can be pushed out
  //! after a correction moved a body into it.
  Penetration penetration(double radius, const Eigen::Vector3d& center) const;

  //! The operator's reaction force (world, N) at `at` (world, m) on the body with this contact id, for the next
  //! step() only: it marks the body as touched (slowed corrections) and pushes it. The floor and kNoContact are
  //! ignored. The latest one stays readable (applied_force()).
  void apply_force(int contact_id, const Eigen::Vector3d& force_n, const Eigen::Vector3d& at);
  //! The last force recorded on body `index` and its point of application (zero before any).
  Eigen::Vector3d applied_force(int index) const;
  Eigen::Vector3d applied_force_point(int index) const;


 private:
  void step_body(PreparedBody::Impl& b);
  double blend_of(const PreparedBody::Impl& b) const;
  void pass_touches_on();
  static std::unique_ptr<PreparedBody> prepare_body(std::uint32_t object_id, const Eigen::Vector3d& size_m,
                                                    const std::vector<std::vector<Eigen::Vector3d>>& hulls,
                                                    double mass_kg, double friction, double restitution,
                                                    const Pose& initial);
  struct Impl;
  PhysicsConfig config_;
  std::unique_ptr<Impl> impl_;
  std::uint64_t steps_ = 0;
  std::uint64_t dropped_substeps_ = 0;
  double command_delay_s_ = 0.0;
};

}  // namespace mmt::master
