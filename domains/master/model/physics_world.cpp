#include "domains/master/model/physics_world.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>

#include "common/bullet/convert.hpp"
#include "common/bullet/hull.hpp"
#include "common/bullet/mass_properties.hpp"
#include "common/bullet/reserved_world.hpp"
#include "common/bullet/solver.hpp"
#include "common/error.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#pragma GCC diagnostic ignored "-Wpedantic"
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionDispatch/btSimulationIslandManager.h>
#include <LinearMath/btConvexHullComputer.h>
#pragma GCC diagnostic pop

namespace mmt::master {
namespace {

using bullet::from_bt;
using bullet::to_bt;
btTransform translation(const Eigen::Vector3d& p) { return btTransform(btQuaternion::getIdentity(), to_bt(p)); }

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
constexpr int kMaxParts = 16;  // of a compound body (the IDL's bound)
bool valid_pose(const Pose& p) {
  return p.position.allFinite() && p.orientation.coeffs().allFinite() && p.orientation.norm() > 1e-9;
}

// Collision groups: the floor and the bodies' carriers simulate together (Bullet's default group); a compound's
// parts are query-only objects that meet only our queries, which carry kQueryGroup.
constexpr int kSimGroup = btBroadphaseProxy::DefaultFilter;
constexpr int kPartGroup = 1 << 6;
constexpr int kQueryGroup = 1 << 7;
// userIndex2 of a compound's carrier: simulated (floor, other bodies), never met by a query (its parts are).
constexpr int kCarrierOnly = -2;

// An entry with part -1 skips every part of its body; one with part k only that part.
bool ignored(std::span<const Surface> ignore, int id, int part) {
  return std::any_of(ignore.begin(), ignore.end(),
                     [&](const Surface& s) { return s.contact_id == id && (s.part == -1 || s.part == part); });
}
int contact_id_of(const btCollisionObject* obj) { return obj->getUserIndex(); }
// A compound's part (each is a Bullet body of its own); -1 for a convex body and the floor.
int part_of(const btCollisionObject* obj) { return obj->getUserIndex2(); }
bool skipped(std::span<const Surface> ignore, const btBroadphaseProxy* proxy) {
  const auto* obj = static_cast<const btCollisionObject*>(proxy->m_clientObject);
  return part_of(obj) == kCarrierOnly || ignored(ignore, contact_id_of(obj), part_of(obj));
}

// Rotation by angular velocity w over dt (world frame), as a unit quaternion.
Eigen::Quaterniond rotation_increment(const Eigen::Vector3d& w, double dt) { return so3_exp(w * dt); }

// Closest hit, skipping ignored contact ids.
class ClosestSweep final : public btCollisionWorld::ClosestConvexResultCallback {
 public:
  ClosestSweep(const btVector3& from, const btVector3& to, std::span<const Surface> ignore)
      : ClosestConvexResultCallback(from, to), ignore_(ignore) {
    m_collisionFilterGroup = kSimGroup | kQueryGroup;
  }
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    return ClosestConvexResultCallback::needsCollision(proxy) && !skipped(ignore_, proxy);
  }

 private:
  std::span<const Surface> ignore_;
};

// Every body's hit, kept sorted by fraction in a caller-owned span. m_closestHitFraction stays at 1 so Bullet
// reports each body rather than only those closer than the best so far.
class AllSweep final : public btCollisionWorld::ConvexResultCallback {
 public:
  AllSweep(std::span<const Surface> ignore, std::span<SweepHit> out) : ignore_(ignore), out_(out) {
    m_collisionFilterGroup = kSimGroup | kQueryGroup;
  }
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    return ConvexResultCallback::needsCollision(proxy) && !skipped(ignore_, proxy);
  }
  btScalar addSingleResult(btCollisionWorld::LocalConvexResult& r, bool normal_in_world) override {
    SweepHit h;
    h.part = part_of(r.m_hitCollisionObject);
    h.hit = true;
    h.fraction = static_cast<double>(r.m_hitFraction);
    const btVector3 n = normal_in_world
                            ? r.m_hitNormalLocal
                            : r.m_hitCollisionObject->getWorldTransform().getBasis() * r.m_hitNormalLocal;
    h.normal = from_bt(n).normalized();
    h.point = from_bt(r.m_hitPointLocal);
    h.contact_id = contact_id_of(r.m_hitCollisionObject);
    std::size_t pos = count_;
    if (count_ < out_.size()) {
      ++count_;
    } else if (count_ == 0 || h.fraction >= out_[count_ - 1].fraction) {
      return r.m_hitFraction;  // full, and farther than everything kept
    } else {
      pos = count_ - 1;
    }
    while (pos > 0 && out_[pos - 1].fraction > h.fraction) {
      out_[pos] = out_[pos - 1];
      --pos;
    }
    out_[pos] = h;
    return r.m_hitFraction;
  }
  int count() const { return static_cast<int>(count_); }

 private:
  std::span<const Surface> ignore_;
  std::span<SweepHit> out_;
  std::size_t count_ = 0;
};

// Deepest penetrating contact of the query object with anything else.
class DeepestContact final : public btCollisionWorld::ContactResultCallback {
 public:
  explicit DeepestContact(const btCollisionObject* self) : self_(self) {
    m_collisionFilterGroup = kSimGroup | kQueryGroup;
  }
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    return ContactResultCallback::needsCollision(proxy) && !skipped({}, proxy);
  }
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int,
                           const btCollisionObjectWrapper* b, int, int) override {
    const double distance = static_cast<double>(cp.getDistance());
    if (distance >= 0.0 || -distance <= result.depth_m) return 0;
    // m_normalWorldOnB points from B toward A.
    const bool self_is_a = a->getCollisionObject() == self_;
    result.depth_m = -distance;
    result.direction = (self_is_a ? 1.0 : -1.0) * from_bt(cp.m_normalWorldOnB).normalized();
    result.point = from_bt(self_is_a ? cp.getPositionWorldOnB() : cp.getPositionWorldOnA());
    result.contact_id = contact_id_of(self_is_a ? b->getCollisionObject() : a->getCollisionObject());
    return 0;
  }
  Penetration result;

 private:
  const btCollisionObject* self_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------------------------

// One step of a body's past: where the model had it, how fast, and the corrections applied so far (so that a
// delayed pose is compared with the model as it was at its capture, and corrections made since are not counted
// twice).
struct HistoryEntry {
  Pose pose;
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero(), angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d corrected_position = Eigen::Vector3d::Zero(), corrected_rotation = Eigen::Vector3d::Zero();
};
constexpr int kHistorySteps = 1024;  // 1 s at 1 kHz: older poses are carried forward at constant velocity

struct PreparedBody::Impl {
  std::uint32_t object_id = 0;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double mass_kg = 0.0;
  double friction = 0.0;
  // A learned update of mass and friction, ramped in from (from_*) by `progress` in [0, 1].
  double from_mass_kg = 0.0, from_friction = 0.0, to_mass_kg = 0.0, to_friction = 0.0;
  double progress = 1.0;
  bool ramp_parameters(double g, double dt, double rate_n_per_s);  // true when they changed
  // Mass properties: the principal frame (origin at the centre of mass, axes the principal axes) in the object
  // frame, and the principal moments of inertia per kilogram.
  Pose principal;
  Eigen::Vector3d inertia_per_kg = Eigen::Vector3d::Ones();
  // Destroyed in reverse: carrier, parts, then shapes. The carrier is the dynamic Bullet body (its shape in the
  // principal frame): a box's or a hull's is also what the queries meet; a compound's carrier is the hull of all
  // its parts and only simulates (floor, other bodies), while each part is a query-only collision object that
  // follows it, so every query meets convex shapes only and Bullet's compound contact algorithm (which allocates
  // on each contact test) never runs on the haptic thread.
  std::vector<std::unique_ptr<btConvexShape>> shapes;  // the parts' (compounds only)
  std::unique_ptr<btConvexShape> carrier_shape;
  std::vector<std::unique_ptr<btCollisionObject>> parts;
  std::unique_ptr<btRigidBody> carrier;
  bool hull = false;  // hull shapes were shrunk by kHullMarginM (Bullet adds the margin back outside them)
  // Tracking state.
  Pose pose;           // of the object frame
  Pose previous_pose;  // before the latest step(), for carried()
  bool has_target = false;
  double target_age_s = 0.0;  // since the latest set_target()'s capture
  double lookback_s = 0.0;    // how far back the latest target was compared with the model (its loop delay)
  Eigen::Vector3d face_normal = Eigen::Vector3d::UnitX();  // the latest face the slave met (set_face)
  double face_age_s = 1e9;                                  // since then
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   // the tracked ones, for the tracked mode
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d error_position = Eigen::Vector3d::Zero();    // what corrections still have to remove
  Eigen::Vector3d error_rotation = Eigen::Vector3d::Zero();    // rotation vector, world
  Eigen::Vector3d corrected_position = Eigen::Vector3d::Zero(), corrected_rotation = Eigen::Vector3d::Zero();
  std::vector<HistoryEntry> history;  // ring of kHistorySteps, allocated when prepared
  std::uint64_t history_head = 0;     // entries written
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_point = Eigen::Vector3d::Zero();
  bool touched = false;          // apply_force() since the latest step()
  double untouched_s = 1e9;      // since the latest touch
  double correction_shift_m = 0.0;  // how far the latest step's correction moved the touched point
  double correction_work_j = 0.0;   // the corrections' work on the operator over the run, J

  Pose carrier_pose() const;  // of the principal frame
  void set_pose(const Pose& p);   // moves the carrier and the parts there
  void follow_carrier();          // pose (and the parts) from the carrier, after a step
  const HistoryEntry* at_age(double age_s, double dt) const;
  void record();
  Eigen::Vector3d correct(double fraction, bool on_floor, bool in_contact, double allowed_shift_m);
  void dead_reckon(double dt, double max_extrapolation_s);
  void set_dynamic(bool on, double max_extrapolation_s);
  bool dynamic = true;  // its carrier's mode (set_dynamic)
  double contact_band_m = 0.0;  // horizontal errors within this are left alone while touched (set per step)
  bool face_fresh = false;      // a face the slave met decides the error along its normal (set per step)
  bool tipped_by(const Eigen::Vector3d& f, const Eigen::Vector3d& p, const Eigen::Vector3d& com, double g) const;
};

PreparedBody::PreparedBody(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PreparedBody::~PreparedBody() = default;
std::uint32_t PreparedBody::object_id() const { return impl_->object_id; }

struct PhysicsWorld::Impl {
  // Construction order; ~Impl takes every body out of the world before the members go in reverse order.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<bullet::ReservingSolver> solver;
  std::unique_ptr<bullet::ReservingWorld> world;
  std::unique_ptr<btBoxShape> floor_shape;
  std::unique_ptr<btRigidBody> floor_body;
  std::unique_ptr<btSphereShape> query_sphere;  // radius set per query; never in the world
  std::unique_ptr<btCollisionObject> query_object;
  std::vector<std::unique_ptr<PreparedBody>> bodies;
  double blend = 0.0;  // fraction of the remaining error removed per step, 1 − exp(−dt/τ)

  ~Impl() {
    if (!world) return;
    for (auto& b : bodies) {
      for (auto& part : b->impl_->parts) world->removeCollisionObject(part.get());
      world->removeRigidBody(b->impl_->carrier.get());
    }
    if (floor_body) world->removeRigidBody(floor_body.get());
  }

  // An index out of range is a caller's broken invariant (indices come from add() and find()), never a user's
  // mistake: it aborts, also on the haptic thread, instead of throwing there.
  PreparedBody::Impl& body(int index) const {
    MMT_DEMAND(index >= 0 && index < static_cast<int>(bodies.size()), "PhysicsWorld: body index out of range");
    return *bodies[static_cast<std::size_t>(index)]->impl_;
  }
};

PhysicsWorld::PhysicsWorld(const PhysicsConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  MMT_THROW_UNLESS(config.step_s > 0.0 && std::isfinite(config.step_s), "PhysicsConfig.step_s must be > 0");
  MMT_THROW_UNLESS(config.collision_margin_m > 0.0 && config.collision_margin_m < 0.01,
                   "PhysicsConfig.collision_margin_m must be in (0, 0.01) m");
  MMT_THROW_UNLESS(std::isfinite(config.gravity), "PhysicsConfig.gravity must be finite");
  MMT_THROW_UNLESS(config.correction_time_constant_s > 0.0 && std::isfinite(config.correction_time_constant_s),
                   "PhysicsConfig.correction_time_constant_s must be > 0");
  MMT_THROW_UNLESS(config.contact_correction_speed_m_s > 0.0 && std::isfinite(config.contact_correction_speed_m_s),
                   "PhysicsConfig.contact_correction_speed_m_s must be > 0");
  MMT_THROW_UNLESS(config.contact_deadband_m >= 0.0 && config.contact_deadband_m < 0.05,
                   "PhysicsConfig.contact_deadband_m must be in [0, 0.05) m");
  MMT_THROW_UNLESS(config.stale_after_s > 0.0 && std::isfinite(config.stale_after_s),
                   "PhysicsConfig.stale_after_s must be > 0");
  MMT_THROW_UNLESS(config.max_extrapolation_s >= 0.0 && std::isfinite(config.max_extrapolation_s),
                   "PhysicsConfig.max_extrapolation_s must be >= 0");
  MMT_THROW_UNLESS(config.parameter_force_rate_n_per_s > 0.0 && std::isfinite(config.parameter_force_rate_n_per_s),
                   "PhysicsConfig.parameter_force_rate_n_per_s must be > 0");
  MMT_THROW_UNLESS(config.floor_friction >= 0.0 && std::isfinite(config.floor_friction),
                   "PhysicsConfig.floor_friction must be >= 0");
  MMT_THROW_UNLESS(config.floor_half_extent_m > 0.0 && std::isfinite(config.floor_half_extent_m),
                   "PhysicsConfig.floor_half_extent_m must be > 0");
  MMT_THROW_UNLESS(config.max_bodies >= 1, "PhysicsConfig.max_bodies must be >= 1");
  MMT_THROW_UNLESS(config.face_fresh_s >= 0.0 && std::isfinite(config.face_fresh_s),
                   "PhysicsConfig.face_fresh_s must be >= 0");
  MMT_THROW_UNLESS(config.dynamic_correction_per_lookback >= 0.0 && std::isfinite(config.dynamic_correction_per_lookback),
                   "PhysicsConfig.dynamic_correction_per_lookback must be >= 0");

  Impl& w = *impl_;
  w.blend = 1.0 - std::exp(-config.step_s / config.correction_time_constant_s);
  w.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.collision_config.get());
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  bullet::reserve_broadphase(*w.broadphase);  // nothing grows on the haptic thread (common/bullet/reserved_world)
  w.solver = std::make_unique<bullet::ReservingSolver>();
  w.solver->reserve(kMaxParts * config.max_bodies);
  w.world = std::make_unique<bullet::ReservingWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(),
                                                     w.collision_config.get());
  w.world->setGravity(btVector3(0, 0, static_cast<btScalar>(config.gravity)));
  bullet::use_holding_friction(w.world->getSolverInfo());  // as the remote world's
  // The floor is static and tracked bodies never deactivate, so only active objects need new AABBs.
  w.world->setForceUpdateAllAabbs(false);
  w.world->reserve(kMaxParts * config.max_bodies);
  w.bodies.reserve(static_cast<std::size_t>(config.max_bodies));

  constexpr double kFloorHalfThickness = 0.05;
  const auto h = static_cast<btScalar>(config.floor_half_extent_m);
  w.floor_shape = std::make_unique<btBoxShape>(btVector3(h, h, static_cast<btScalar>(kFloorHalfThickness)));
  w.floor_shape->setMargin(static_cast<btScalar>(config.collision_margin_m));
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, w.floor_shape.get());
  info.m_startWorldTransform = translation(Eigen::Vector3d(0, 0, -kFloorHalfThickness));
  info.m_friction = static_cast<btScalar>(config.floor_friction);
  w.floor_body = std::make_unique<btRigidBody>(info);
  w.floor_body->setUserIndex(kFloorContact);
  w.world->addRigidBody(w.floor_body.get());

  w.query_sphere = std::make_unique<btSphereShape>(btScalar(0.005));
  w.query_object = std::make_unique<btCollisionObject>();
  w.query_object->setCollisionShape(w.query_sphere.get());
  w.query_object->setUserIndex(kNoContact);
}

PhysicsWorld::~PhysicsWorld() = default;

std::unique_ptr<PreparedBody> PhysicsWorld::prepare_box(std::uint32_t object_id, const Eigen::Vector3d& size_m,
                                                        double mass_kg, double friction, double restitution,
                                                        const Pose& initial) {
  return prepare_body(object_id, size_m, {}, mass_kg, friction, restitution, initial);
}

namespace {
// Hull points as Bullet takes them: 4 to 4096, finite, spanning a volume (a flat or collinear set encloses
// nothing: the proxy would fall through it). Extends `bounds` by them.
void check_hull(const std::vector<Eigen::Vector3d>& points, Eigen::AlignedBox3d& bounds) {
  MMT_THROW_UNLESS(points.size() >= 4 && points.size() <= 4096, "prepare_hull: 4 to 4096 hull points");
  Eigen::AlignedBox3d own;
  for (const auto& p : points) {
    MMT_THROW_UNLESS(finite(p), "prepare_hull: hull points must be finite");
    own.extend(p);
  }
  const Eigen::Vector3d c = own.center();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - c) * (p - c).transpose();
  MMT_THROW_UNLESS(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov / static_cast<double>(points.size()))
                           .eigenvalues()
                           .minCoeff() > 1e-8,
                   "prepare_hull: the hull points are flat (they enclose no volume)");
  bounds.extend(own);
}

// Hulls are shrunk by the margin (common/bullet/hull.hpp): the surface the proxy meets is the points' hull.
std::unique_ptr<btConvexHullShape> hull_shape(const std::vector<Eigen::Vector3d>& points) {
  std::unique_ptr<btConvexHullShape> shape = bullet::shrunk_hull_shape(points, kHullMarginM);
  if (!shape) throw ConfigError("prepare_hull: the hull points enclose too little volume to model");
  return shape;
}

}  // namespace

Pose PreparedBody::Impl::carrier_pose() const { return pose * principal; }

void PreparedBody::Impl::set_pose(const Pose& p) {
  pose = p;
  carrier->setWorldTransform(to_bt(carrier_pose()));
  carrier->setInterpolationWorldTransform(carrier->getWorldTransform());
  for (auto& part : parts) part->setWorldTransform(to_bt(pose));
}

void PreparedBody::Impl::follow_carrier() {
  pose = from_bt(carrier->getWorldTransform()) * principal.inverse();
  for (auto& part : parts) part->setWorldTransform(to_bt(pose));
}

void PreparedBody::Impl::record() {
  HistoryEntry& h = history[history_head % kHistorySteps];
  h.pose = pose;
  h.linear_velocity = from_bt(carrier->getLinearVelocity());
  h.angular_velocity = from_bt(carrier->getAngularVelocity());
  h.corrected_position = corrected_position;
  h.corrected_rotation = corrected_rotation;
  ++history_head;
}

const HistoryEntry* PreparedBody::Impl::at_age(double age_s, double dt) const {
  const auto back = static_cast<std::uint64_t>(std::llround(std::max(0.0, age_s) / dt));
  if (back >= history_head || back >= static_cast<std::uint64_t>(kHistorySteps)) return nullptr;
  return &history[(history_head - 1 - back) % kHistorySteps];
}

std::unique_ptr<PreparedBody> PhysicsWorld::prepare_hull(std::uint32_t object_id,
                                                         const std::vector<Eigen::Vector3d>& points,
                                                         double mass_kg, double friction, double restitution,
                                                         const Pose& initial) {
  Eigen::AlignedBox3d bounds;
  check_hull(points, bounds);
  return prepare_body(object_id, bounds.sizes(), {points}, mass_kg, friction, restitution, initial);
}

std::unique_ptr<PreparedBody> PhysicsWorld::prepare_compound(std::uint32_t object_id,
                                                             const std::vector<std::vector<Eigen::Vector3d>>& parts,
                                                             double mass_kg, double friction, double restitution,
                                                             const Pose& initial) {
  MMT_THROW_UNLESS(parts.size() >= 2 && parts.size() <= static_cast<std::size_t>(kMaxParts),
                   "prepare_compound: 2 to 16 convex parts");
  Eigen::AlignedBox3d bounds;
  for (const auto& part : parts) check_hull(part, bounds);
  return prepare_body(object_id, bounds.sizes(), parts, mass_kg, friction, restitution, initial);
}

std::unique_ptr<PreparedBody> PhysicsWorld::prepare_body(std::uint32_t object_id, const Eigen::Vector3d& size_m,
                                                         const std::vector<std::vector<Eigen::Vector3d>>& hulls,
                                                         double mass_kg, double friction, double restitution,
                                                         const Pose& initial) {
  MMT_THROW_UNLESS(object_id >= 1 && object_id <= static_cast<std::uint32_t>(std::numeric_limits<int>::max()),
                   "prepare_box: object_id must be in [1, INT32_MAX] (0 is the floor)");
  MMT_THROW_UNLESS(finite(size_m) && size_m.minCoeff() > 0.0, "prepare_box: box edges must be > 0");
  MMT_THROW_UNLESS(mass_kg > 0.0 && std::isfinite(mass_kg), "prepare_box: mass_kg must be > 0");
  MMT_THROW_UNLESS(friction >= 0.0 && std::isfinite(friction), "prepare_box: friction must be >= 0");
  MMT_THROW_UNLESS(restitution >= 0.0 && restitution <= 1.0, "prepare_box: restitution must be in [0, 1]");
  MMT_THROW_UNLESS(valid_pose(initial), "prepare_box: initial pose must be finite");

  auto impl = std::make_unique<PreparedBody::Impl>();
  impl->object_id = object_id;
  impl->size = size_m;
  impl->mass_kg = mass_kg;
  impl->friction = friction;
  impl->pose.position = initial.position;
  impl->pose.orientation = initial.orientation.normalized();
  impl->previous_pose = impl->pose;
  impl->hull = !hulls.empty();
  const bullet::MassProperties mp =
      hulls.empty() ? bullet::box_mass_properties(size_m) : bullet::hull_mass_properties(hulls);
  impl->principal = mp.principal;
  impl->inertia_per_kg = mp.inertia_per_kg;
  // The carrier: the shape in the principal frame (a box is its own), mass and inertia, the body's friction.
  if (hulls.empty()) {
    impl->carrier_shape = std::make_unique<btBoxShape>(to_bt(0.5 * size_m));
  } else {
    std::vector<Eigen::Vector3d> all;
    for (const auto& hull : hulls) all.insert(all.end(), hull.begin(), hull.end());
    for (auto& q : all) q = mp.principal.orientation.conjugate() * (q - mp.principal.position);
    impl->carrier_shape = hull_shape(all);
  }
  btRigidBody::btRigidBodyConstructionInfo info(mass_kg, nullptr, impl->carrier_shape.get(),
                                                to_bt(mass_kg * mp.inertia_per_kg));
  info.m_friction = static_cast<btScalar>(friction);
  info.m_restitution = static_cast<btScalar>(restitution);
  info.m_startWorldTransform = to_bt(impl->carrier_pose());
  impl->carrier = std::make_unique<btRigidBody>(info);
  impl->carrier->setActivationState(DISABLE_DEACTIVATION);  // a body at rest must still feel the first touch
  impl->carrier->setUserIndex(static_cast<int>(object_id));
  impl->carrier->setUserIndex2(hulls.size() > 1 ? kCarrierOnly : -1);
  if (hulls.size() > 1) {  // a compound: its parts are what the queries meet
    for (std::size_t k = 0; k < hulls.size(); ++k) {
      impl->shapes.push_back(hull_shape(hulls[k]));
      auto& part = impl->parts.emplace_back(std::make_unique<btCollisionObject>());
      part->setCollisionShape(impl->shapes.back().get());
      part->setWorldTransform(to_bt(impl->pose));
      part->setUserIndex(static_cast<int>(object_id));
      part->setUserIndex2(static_cast<int>(k));
    }
  }
  impl->history.resize(kHistorySteps);
  return std::unique_ptr<PreparedBody>(new PreparedBody(std::move(impl)));
}

const char* PhysicsWorld::refusal(const PreparedBody* body) const noexcept {
  if (body == nullptr) return "PhysicsWorld::add: null body";
  if (body_count() >= config_.max_bodies) return "PhysicsWorld::add: world is full (PhysicsConfig.max_bodies)";
  if (find(body->object_id()) >= 0) return "PhysicsWorld::add: duplicate object_id";
  if (!(body->impl_->size.minCoeff() > 2.0 * config_.collision_margin_m))
    return "PhysicsWorld::add: box edges must exceed twice the collision margin";
  if (body->impl_->hull && config_.collision_margin_m != kHullMarginM)
    return "PhysicsWorld::add: hulls are prepared for the default collision margin (PhysicsConfig)";
  return nullptr;
}

int PhysicsWorld::add(std::unique_ptr<PreparedBody> body) {
  if (const char* why = refusal(body.get())) throw ConfigError(why);
  Impl& w = *impl_;
  PreparedBody::Impl& b = *body->impl_;
  for (auto& shape : b.shapes) shape->setMargin(static_cast<btScalar>(config_.collision_margin_m));
  b.carrier_shape->setMargin(static_cast<btScalar>(config_.collision_margin_m));
  w.world->addRigidBody(b.carrier.get(), kSimGroup, btBroadphaseProxy::AllFilter & ~kPartGroup);
  b.set_dynamic(false, config_.max_extrapolation_s);  // until the operator touches it
  for (auto& part : b.parts) w.world->addCollisionObject(part.get(), kPartGroup, kQueryGroup);
  w.bodies.push_back(std::move(body));
  return body_count() - 1;
}

int PhysicsWorld::body_count() const { return static_cast<int>(impl_->bodies.size()); }
int PhysicsWorld::capacity() const { return config_.max_bodies; }

int PhysicsWorld::find(std::uint32_t object_id) const {
  const auto& bodies = impl_->bodies;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i]->impl_->object_id == object_id) return static_cast<int>(i);
  }
  return -1;
}

std::uint32_t PhysicsWorld::object_id(int index) const { return impl_->body(index).object_id; }
Pose PhysicsWorld::body_pose(int index) const { return impl_->body(index).pose; }
Eigen::Vector3d PhysicsWorld::body_size(int index) const { return impl_->body(index).size; }
Eigen::Vector3d PhysicsWorld::body_centre(int index) const {
  const auto& b = impl_->body(index);
  return b.pose * b.principal.position;
}

// The error is measured against the model as it was at the capture (its history), less the corrections applied
// since: the model's own motion since then (a push, friction, a fall) carries the pose to the present. A capture
// older than the history is carried forward at its velocity instead.
bool PhysicsWorld::set_target(int index, const Pose& target, const Eigen::Vector3d& linear_velocity,
                              const Eigen::Vector3d& angular_velocity, double age_s,
                              const Eigen::Vector3d& unobserved_axis) {
  PreparedBody::Impl& b = impl_->body(index);
  if (!(valid_pose(target) && finite(linear_velocity) && finite(angular_velocity) && std::isfinite(age_s) &&
        finite(unobserved_axis)))
    return false;
  const double age = std::max(0.0, age_s);
  const Eigen::Quaterniond q = target.orientation.normalized();
  const Eigen::Vector3d before = b.error_position;
  // A body the operator moves leads the remote one by the commands' delay: compare with the model that far back.
  const double lookback = age + (b.dynamic ? command_delay_s_ : 0.0);
  if (const HistoryEntry* then = b.at_age(lookback, config_.step_s)) {
    b.error_position = target.position - then->pose.position - (b.corrected_position - then->corrected_position);
    b.error_rotation = so3_log(q * then->pose.orientation.conjugate()) - (b.corrected_rotation - then->corrected_rotation);
  } else {
    const double ahead = std::min(age, config_.max_extrapolation_s);
    b.error_position = target.position + linear_velocity * ahead - b.pose.position;
    b.error_rotation = so3_log(rotation_increment(angular_velocity, ahead) * q * b.pose.orientation.conjugate());
  }
  // A can's spin since the capture is the model's own (its contacts roll it): not an error the tracker can see.
  if (unobserved_axis.squaredNorm() > 0.0) {
    const Eigen::Vector3d a = unobserved_axis.normalized();
    b.error_rotation -= a * a.dot(b.error_rotation);
  }
  if (b.face_age_s <= config_.face_fresh_s) {  // along the face's normal the slave's touch knows better
    const Eigen::Vector3d& n = b.face_normal;
    b.error_position += n * (n.dot(before) - n.dot(b.error_position));
  }
  b.linear_velocity = linear_velocity;
  b.angular_velocity = angular_velocity;
  b.has_target = true;
  b.target_age_s = age;
  b.lookback_s = lookback;
  return true;
}

// The face's offset is measured against the model as it was `age_s` ago: corrections since then already moved it.
bool PhysicsWorld::set_face(int index, const Eigen::Vector3d& normal, double offset_m, double age_s) {
  PreparedBody::Impl& b = impl_->body(index);
  if (!b.has_target) return false;  // a face alone does not place a body the tracker has not
  if (!(finite(normal) && std::abs(normal.norm() - 1.0) < 1e-3 && std::isfinite(offset_m) && std::isfinite(age_s)))
    return false;
  const HistoryEntry* then = b.at_age(std::max(0.0, age_s), config_.step_s);
  if (!then) return false;
  const Eigen::Vector3d n = normal.normalized();
  const double e = offset_m - n.dot(b.corrected_position - then->corrected_position);
  b.error_position += n * (e - n.dot(b.error_position));
  b.face_normal = n;
  b.face_age_s = 0.0;
  return true;
}

double PhysicsWorld::correction_shift_m(int index) const { return impl_->body(index).correction_shift_m; }

void PhysicsWorld::set_command_delay(double delay_s) {
  if (std::isfinite(delay_s) && delay_s >= 0.0) command_delay_s_ = std::min(delay_s, 0.5);  // the history's reach
}

double PhysicsWorld::correction_energy_j() const {
  double sum = 0.0;
  for (const auto& b : impl_->bodies) sum += b->impl_->correction_work_j;
  return sum;
}

void PhysicsWorld::set_pushable(bool pushable) { config_.pushable = pushable; }

void PhysicsWorld::hold(int index) {
  PreparedBody::Impl& b = impl_->body(index);
  b.error_position.setZero();
  b.error_rotation.setZero();
  b.linear_velocity.setZero();
  b.angular_velocity.setZero();
}

bool PhysicsWorld::has_target(int index) const { return impl_->body(index).has_target; }
double PhysicsWorld::target_age_s(int index) const { return impl_->body(index).target_age_s; }
bool PhysicsWorld::stale(int index) const {
  const PreparedBody::Impl& b = impl_->body(index);
  return b.has_target && b.target_age_s > config_.stale_after_s;
}

Eigen::Vector3d PhysicsWorld::carried(int contact_id, const Eigen::Vector3d& point) const {
  if (contact_id <= kFloorContact) return point;
  const int index = find(static_cast<std::uint32_t>(contact_id));
  if (index < 0) return point;
  const PreparedBody::Impl& b = impl_->body(index);
  return b.pose.position + b.pose.orientation * (b.previous_pose.orientation.conjugate() *
                                                 (point - b.previous_pose.position));
}



// Learned parameters enter by a linear path from the old to the new values, at a pace that keeps the friction
// force μ·m·g changing by at most rate·dt per step: its slope along the path is bounded by
// g·(|Δμ|·max m + max μ·|Δm|), so the felt force of a sliding push cannot step however large the update.
bool PreparedBody::Impl::ramp_parameters(double g, double dt, double rate_n_per_s) {
  if (progress >= 1.0) return false;
  const double dmu = std::abs(to_friction - from_friction), dm = std::abs(to_mass_kg - from_mass_kg);
  const double slope = g * (dmu * std::max(from_mass_kg, to_mass_kg) + std::max(from_friction, to_friction) * dm);
  progress = slope > 0.0 ? std::min(1.0, progress + rate_n_per_s * dt / slope) : 1.0;
  friction = from_friction + progress * (to_friction - from_friction);
  mass_kg = from_mass_kg + progress * (to_mass_kg - from_mass_kg);
  return true;
}

bool PhysicsWorld::set_parameters(int index, double mass_kg, double friction) {
  PreparedBody::Impl& b = impl_->body(index);
  if (!(mass_kg > 0.0 && std::isfinite(mass_kg) && friction >= 0.0 && std::isfinite(friction))) return false;
  b.from_mass_kg = b.mass_kg;
  b.from_friction = b.friction;
  b.to_mass_kg = mass_kg;
  b.to_friction = friction;
  b.progress = 0.0;
  return true;
}

double PhysicsWorld::body_mass_kg(int index) const { return impl_->body(index).mass_kg; }
double PhysicsWorld::body_friction(int index) const { return impl_->body(index).friction; }

namespace {
// A body resting on the floor is held there by it: the tracker's noise in height and tilt (a fraction of a
// millimetre, a few tenths of a degree) is not corrected on a dynamic body, or the solver and the corrections
// would fight under the operator's hand. Beyond these, a real fall or tip is.
constexpr double kFloorBandM = 0.002;
constexpr double kTiltBandRad = 2.0 * M_PI / 180.0;
// A body stays dynamic after the last touch until poses captured after it arrive (their age), and this long more.
constexpr double kReleaseS = 0.1;
double deadband(double e, double band) { return std::abs(e) <= band ? 0.0 : e - std::copysign(band, e); }
}  // namespace

// Removes a fraction of the remaining error by moving the body; in contact no faster than the touched point may
// move (`allowed_shift_m` per step). Returns the touched point's move.
Eigen::Vector3d PreparedBody::Impl::correct(double fraction, bool on_floor, bool in_contact, double allowed_shift_m) {
  Eigen::Vector3d ep = error_position, er = error_rotation;
  if (on_floor) {
    ep.z() = deadband(ep.z(), kFloorBandM);
    er.x() = deadband(er.x(), kTiltBandRad);
    er.y() = deadband(er.y(), kTiltBandRad);
  }
  if (in_contact && contact_band_m > 0.0) {  // under the hand: the tracker's noise is not rendered
    // ... but a face the slave just met is no noise: its normal component is kept whole.
    const Eigen::Vector3d along = face_fresh ? Eigen::Vector3d(face_normal * face_normal.dot(ep)) : Eigen::Vector3d::Zero();
    ep -= along;
    const double e = ep.head<2>().norm();
    ep.head<2>() *= e > contact_band_m ? (e - contact_band_m) / e : 0.0;
    ep += along;
    // A turn moves the touched point by its lever: the band is the same millimetre there.
    er.z() = deadband(er.z(), contact_band_m / std::max(0.01, (force_point - pose.position).head<2>().norm()));
  }
  const Eigen::Vector3d arm = force_point - pose.position;
  const auto shift = [&](double f) -> Eigen::Vector3d { return f * ep + (so3_exp(f * er) * arm - arm); };
  if (in_contact) {
    const double moved = shift(fraction).norm();
    if (moved > allowed_shift_m) fraction *= allowed_shift_m / moved;  // linear in the fraction for such steps
  }
  Pose next;
  next.position = pose.position + fraction * ep;
  next.orientation = (so3_exp(fraction * er) * pose.orientation).normalized();
  error_position -= fraction * ep;
  error_rotation -= fraction * er;
  corrected_position += fraction * ep;
  corrected_rotation += fraction * er;
  set_pose(next);
  return in_contact ? shift(fraction) : Eigen::Vector3d::Zero();
}

// Whether force f at p tips the body over the edge of its footprint it leans toward: its moment about that edge
// beats the weight's. The footprint is the bounding box's face toward the floor (exact for a box resting on a
// face, an approximation for hulls); the edge is the footprint's support point along the force's horizontal
// direction (or the lean of p, for a press).
bool PreparedBody::Impl::tipped_by(const Eigen::Vector3d& f, const Eigen::Vector3d& p, const Eigen::Vector3d& com,
                                   double g) const {
  Eigen::Vector2d u = f.head<2>();
  if (u.norm() < 0.05) u = (p - com).head<2>();
  if (u.norm() < 1e-9) return false;
  u.normalize();
  const Eigen::Matrix3d axes = pose.orientation.toRotationMatrix();
  int up = 0;
  for (int i = 1; i < 3; ++i) up = std::abs(axes(2, i)) > std::abs(axes(2, up)) ? i : up;
  double reach = 0.0;  // the footprint's extent along u from the centre of mass
  for (int i = 0; i < 3; ++i)
    if (i != up) reach += 0.5 * size[i] * std::abs(axes.col(i).head<2>().dot(u));
  const Eigen::Vector3d edge(com.x() + reach * u.x(), com.y() + reach * u.y(), 0.0);
  const Eigen::Vector3d axis(-u.y(), u.x(), 0.0);  // tipping about it carries the top along u
  const double moment = (p - edge).cross(f).dot(axis) + (com - edge).cross(Eigen::Vector3d(0, 0, -mass_kg * g)).dot(axis);
  return moment > 0.0;
}

// Out of contact the tracker moves the body: kinematic (the solver does not move it, the floor does not push it),
// dead-reckoned at the tracked velocities for at most max_extrapolation_s after the capture, as nothing local
// explains the motion of a body nobody here pushes.
void PreparedBody::Impl::dead_reckon(double dt, double max_extrapolation_s) {
  if (target_age_s >= max_extrapolation_s) return;
  Pose next;
  next.position = pose.position + linear_velocity * dt;
  next.orientation = (rotation_increment(angular_velocity, dt) * pose.orientation).normalized();
  set_pose(next);
}

// Dynamic (mass, inertia, gravity: the solver moves it) or kinematic (we do). Entering the dynamics the body
// keeps the velocity it was dead-reckoned with. Flags and mass only: nothing is allocated.
void PreparedBody::Impl::set_dynamic(bool on, double max_extrapolation_s) {
  if (on == dynamic) return;
  dynamic = on;
  if (on) {
    carrier->setCollisionFlags(carrier->getCollisionFlags() & ~btCollisionObject::CF_KINEMATIC_OBJECT);
    carrier->setMassProps(static_cast<btScalar>(mass_kg), to_bt(mass_kg * inertia_per_kg));
    carrier->updateInertiaTensor();
    const bool fresh = has_target && target_age_s < max_extrapolation_s;
    const Eigen::Vector3d w = fresh ? angular_velocity : Eigen::Vector3d::Zero();
    const Eigen::Vector3d v = fresh ? linear_velocity : Eigen::Vector3d::Zero();
    carrier->setLinearVelocity(to_bt(v + w.cross(pose.orientation * principal.position)));
    carrier->setAngularVelocity(to_bt(w));
  } else {
    carrier->setMassProps(0, btVector3(0, 0, 0));
    carrier->setCollisionFlags(carrier->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    carrier->setLinearVelocity(btVector3(0, 0, 0));
    carrier->setAngularVelocity(btVector3(0, 0, 0));
  }
  carrier->activate(true);
}

// The fraction of the remaining error one step removes: the configured blend, slower on a dynamic body with a
// long lookback (PhysicsConfig::dynamic_correction_per_lookback).
double PhysicsWorld::blend_of(const PreparedBody::Impl& b) const {
  const double tau = config_.dynamic_correction_per_lookback * b.lookback_s;
  if (!b.dynamic || tau <= config_.correction_time_constant_s) return impl_->blend;
  return 1.0 - std::exp(-config_.step_s / tau);
}

void PhysicsWorld::step_body(PreparedBody::Impl& b) {
  const double dt = config_.step_s;
  b.previous_pose = b.pose;
  const bool touched = b.touched;
  b.touched = false;
  b.untouched_s = touched ? 0.0 : b.untouched_s + dt;
  b.set_dynamic(config_.pushable && b.untouched_s <= b.target_age_s + command_delay_s_ + kReleaseS,
                config_.max_extrapolation_s);
  if (b.ramp_parameters(std::abs(config_.gravity), dt, config_.parameter_force_rate_n_per_s)) {
    if (b.dynamic) b.carrier->setMassProps(static_cast<btScalar>(b.mass_kg), to_bt(b.mass_kg * b.inertia_per_kg));
    b.carrier->updateInertiaTensor();
    b.carrier->setFriction(static_cast<btScalar>(b.friction));
  }
  b.correction_shift_m = 0.0;
  b.contact_band_m = config_.contact_deadband_m;
  b.face_fresh = b.face_age_s <= config_.face_fresh_s;
  b.face_age_s += dt;
  if (b.has_target) {
    if (!b.dynamic) b.dead_reckon(dt, config_.max_extrapolation_s);
    b.target_age_s += dt;
    const Eigen::Vector3d moved = b.correct(blend_of(b), b.dynamic, touched, config_.contact_correction_speed_m_s * dt);
    b.correction_shift_m = moved.norm();
    b.correction_work_j -= b.force.dot(moved);  // the surface moved by `moved` against the operator's force
  }
  if (touched && b.dynamic) {
    const Eigen::Vector3d com = from_bt(b.carrier->getWorldTransform().getOrigin());
    Eigen::Vector3d torque = (b.force_point - com).cross(b.force);
    // Bullet's contact solver lets a body under a tipping torque it resists walk (a steady 0.1 N·m moves a
    // 10 cm box 7.5 mm/s): below the torque that tips it, only the yaw part acts — and, for a push below the
    // centre of mass, the part of its height below it, which holds the body up against the floor friction's
    // tipping moment (applied at the centre's height a push tipped a standing can the remote world slides).
    if (!b.tipped_by(b.force, b.force_point, com, std::abs(config_.gravity))) {
      const double below = std::min(0.0, b.force_point.z() - com.z());
      torque.head<2>() = Eigen::Vector3d(0.0, 0.0, below).cross(b.force).head<2>();
    }
    b.carrier->applyCentralForce(to_bt(b.force));
    b.carrier->applyTorque(to_bt(torque));
  }
}

// A body that a dynamic body touches is pushed by it as the operator pushes that one: it counts as touched as
// recently as its pusher (the lesser time since a touch), so it turns dynamic and moves on its own contacts, as in
// the remote world, and turns kinematic again as its pusher does (two bodies resting against each other do not
// keep each other dynamic: neither's time since a touch is reset). The dispatcher's manifolds of this step, no
// allocation.
void PhysicsWorld::pass_touches_on() {
  Impl& w = *impl_;
  const auto carrier_of = [&w](const btCollisionObject* o) -> PreparedBody::Impl* {
    for (auto& body : w.bodies)
      if (body->impl_->carrier.get() == o) return body->impl_.get();
    return nullptr;
  };
  const int manifolds = w.dispatcher->getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* pm = w.dispatcher->getManifoldByIndexInternal(m);
    bool touching = false;
    for (int k = 0; k < pm->getNumContacts() && !touching; ++k)
      touching = pm->getContactPoint(k).getDistance() <= config_.collision_margin_m;
    if (!touching) continue;
    PreparedBody::Impl* a = carrier_of(pm->getBody0());
    PreparedBody::Impl* b = carrier_of(pm->getBody1());
    if (a == nullptr || b == nullptr) continue;  // the floor, or a query object
    if (a->dynamic) b->untouched_s = std::min(b->untouched_s, a->untouched_s);
    if (b->dynamic) a->untouched_s = std::min(a->untouched_s, b->untouched_s);
  }
}

bool PhysicsWorld::body_dynamic(int index) const { return impl_->body(index).dynamic; }

int PhysicsWorld::step() {
  Impl& w = *impl_;
  for (auto& body : w.bodies) step_body(*body->impl_);
  const auto h = static_cast<btScalar>(config_.step_s);
  const int substeps = w.world->stepSimulation(h, 1, h);
  for (auto& body : w.bodies) {
    body->impl_->follow_carrier();
    body->impl_->record();
  }
  pass_touches_on();
  const int dropped = std::max(0, substeps - 1);
  dropped_substeps_ += static_cast<std::uint64_t>(dropped);
  ++steps_;
  return dropped;
}

double PhysicsWorld::bullet_substep_s() const {
  return steps_ == 0 ? 0.0 : static_cast<double>(impl_->world->getSolverInfo().m_timeStep);
}

SweepHit PhysicsWorld::sweep_sphere(double radius, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                    std::span<const Surface> ignore) const {
  MMT_DEMAND(radius > 0.0, "sweep_sphere: radius must be > 0 (ProxyConfig validates it)");
  SweepHit result;
  if ((to - from).squaredNorm() < 1e-24) return result;  // Bullet divides by the sweep length
  Impl& w = *impl_;
  w.query_sphere->setUnscaledRadius(static_cast<btScalar>(radius));
  const btVector3 a = to_bt(from);
  const btVector3 b = to_bt(to);
  ClosestSweep cb(a, b, ignore);
  w.world->convexSweepTest(w.query_sphere.get(), translation(from), translation(to), cb);
  if (!cb.hasHit()) return result;
  result.hit = true;
  result.fraction = static_cast<double>(cb.m_closestHitFraction);
  result.point = from_bt(cb.m_hitPointWorld);
  result.normal = from_bt(cb.m_hitNormalWorld).normalized();
  result.contact_id = contact_id_of(cb.m_hitCollisionObject);
  result.part = part_of(cb.m_hitCollisionObject);
  return result;
}

int PhysicsWorld::sweep_sphere_all(double radius, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                   std::span<const Surface> ignore, std::span<SweepHit> out) const {
  MMT_DEMAND(radius > 0.0, "sweep_sphere_all: radius must be > 0 (ProxyConfig validates it)");
  if (out.empty() || (to - from).squaredNorm() < 1e-24) return 0;
  Impl& w = *impl_;
  w.query_sphere->setUnscaledRadius(static_cast<btScalar>(radius));
  AllSweep cb(ignore, out);
  w.world->convexSweepTest(w.query_sphere.get(), translation(from), translation(to), cb);
  return cb.count();
}

Penetration PhysicsWorld::penetration(double radius, const Eigen::Vector3d& center) const {
  MMT_DEMAND(radius > 0.0, "penetration: radius must be > 0 (ProxyConfig validates it)");
  Impl& w = *impl_;
  w.query_sphere->setUnscaledRadius(static_cast<btScalar>(radius));
  w.query_object->setWorldTransform(translation(center));
  DeepestContact cb(w.query_object.get());
  w.world->contactTest(w.query_object.get(), cb);
  return cb.result;
}

void PhysicsWorld::apply_force(int contact_id, const Eigen::Vector3d& force_n, const Eigen::Vector3d& at) {
  if (contact_id <= kFloorContact) return;
  const int index = find(static_cast<std::uint32_t>(contact_id));
  if (index < 0) return;
  PreparedBody::Impl& b = impl_->body(index);
  if (!force_n.allFinite() || !at.allFinite()) return;
  b.force = force_n;
  b.force_point = at;
  b.touched = true;
}

Eigen::Vector3d PhysicsWorld::applied_force(int index) const { return impl_->body(index).force; }
Eigen::Vector3d PhysicsWorld::applied_force_point(int index) const { return impl_->body(index).force_point; }


}  // namespace mmt::master
