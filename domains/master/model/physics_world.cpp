#include "domains/master/model/physics_world.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>

#include "common/bullet/convert.hpp"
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
#include <LinearMath/btConvexHullComputer.h>
#pragma GCC diagnostic pop

namespace mmt::master {
namespace {

std::atomic<std::uint64_t> g_bullet_allocations{0};

void* counting_alloc(std::size_t size) {
  g_bullet_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size);
}
void counting_free(void* block) { std::free(block); }

// Bullet's default allocator is malloc/free too, so blocks from before the switch are freed correctly.
void install_counting_allocator() {
  static std::once_flag once;
  std::call_once(once, [] { btAlignedAllocSetCustom(counting_alloc, counting_free); });
}

using bullet::from_bt;
using bullet::to_bt;
btTransform translation(const Eigen::Vector3d& p) { return btTransform(btQuaternion::getIdentity(), to_bt(p)); }

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
constexpr int kMaxParts = 16;  // of a compound body (the IDL's bound)
bool valid_pose(const Pose& p) {
  return p.position.allFinite() && p.orientation.coeffs().allFinite() && p.orientation.norm() > 1e-9;
}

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
  return ignored(ignore, contact_id_of(obj), part_of(obj));
}

// Rotation by angular velocity w over dt (world frame), as a unit quaternion.
Eigen::Quaterniond rotation_increment(const Eigen::Vector3d& w, double dt) { return so3_exp(w * dt); }

// Exposes the protected arrays so the constructor can reserve them (no reallocation when bodies are added).
class ReservingWorld final : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  void reserve(int bodies) {
    m_nonStaticRigidBodies.reserve(kMaxParts * bodies);
    m_collisionObjects.reserve(kMaxParts * bodies + 1);
  }
};

// Closest hit, skipping ignored contact ids.
class ClosestSweep final : public btCollisionWorld::ClosestConvexResultCallback {
 public:
  ClosestSweep(const btVector3& from, const btVector3& to, std::span<const Surface> ignore)
      : ClosestConvexResultCallback(from, to), ignore_(ignore) {}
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
  AllSweep(std::span<const Surface> ignore, std::span<SweepHit> out) : ignore_(ignore), out_(out) {}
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
  explicit DeepestContact(const btCollisionObject* self) : self_(self) {}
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

struct PreparedBody::Impl {
  std::uint32_t object_id = 0;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double mass_kg = 0.0;
  double friction = 0.0;
  // A learned update of mass and friction, ramped in from (from_*) by `progress` in [0, 1].
  double from_mass_kg = 0.0, from_friction = 0.0, to_mass_kg = 0.0, to_friction = 0.0;
  double progress = 1.0;
  void ramp_parameters(double g, double dt, double rate_n_per_s);
  // Destroyed in reverse: bodies, then motion state, then shapes. One Bullet body per convex shape: a box, a
  // hull, or each part of a compound, all sharing the one kinematic motion state (Bullet only reads it). Parts
  // as bodies rather than a btCompoundShape: every query then meets convex shapes only, and Bullet's compound
  // contact algorithm, which allocates on each contact test, never runs on the haptic thread.
  std::vector<std::unique_ptr<btConvexShape>> shapes;
  std::unique_ptr<btDefaultMotionState> motion_state;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  bool hull = false;  // hull shapes were shrunk by kHullMargin (Bullet adds the margin back outside them)
  // Tracking state.
  Pose pose;
  Pose previous_pose;  // before the latest step(), for carried()
  bool has_target = false;
  double target_age_s = 0.0;  // since the latest set_target()
  Pose target;
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_point = Eigen::Vector3d::Zero();
  bool touched = false;  // apply_force() since the latest step()
  double correction_shift_m = 0.0;  // how far the latest step's correction moved the touched point
};

PreparedBody::PreparedBody(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PreparedBody::~PreparedBody() = default;
std::uint32_t PreparedBody::object_id() const { return impl_->object_id; }

struct PhysicsWorld::Impl {
  // Construction order; ~Impl takes every body out of the world before the members go in reverse order.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<ReservingWorld> world;
  std::unique_ptr<btBoxShape> floor_shape;
  std::unique_ptr<btRigidBody> floor_body;
  std::unique_ptr<btSphereShape> query_sphere;  // radius set per query; never in the world
  std::unique_ptr<btCollisionObject> query_object;
  std::vector<std::unique_ptr<PreparedBody>> bodies;
  double blend = 0.0;  // fraction of the remaining error removed per step, 1 − exp(−dt/τ)

  ~Impl() {
    if (!world) return;
    for (auto& b : bodies)
      for (auto& part : b->impl_->bodies) world->removeRigidBody(part.get());
    if (floor_body) world->removeRigidBody(floor_body.get());
  }

  PreparedBody::Impl& body(int index) const {
    MMT_THROW_UNLESS(index >= 0 && index < static_cast<int>(bodies.size()), "PhysicsWorld: body index out of range");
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
  MMT_THROW_UNLESS(config.stale_after_s > 0.0 && std::isfinite(config.stale_after_s),
                   "PhysicsConfig.stale_after_s must be > 0");
  MMT_THROW_UNLESS(config.push_damping_n_s_per_m > 0.0 && std::isfinite(config.push_damping_n_s_per_m),
                   "PhysicsConfig.push_damping_n_s_per_m must be > 0");
  MMT_THROW_UNLESS(config.max_extrapolation_s >= 0.0 && std::isfinite(config.max_extrapolation_s),
                   "PhysicsConfig.max_extrapolation_s must be >= 0");
  MMT_THROW_UNLESS(config.parameter_force_rate_n_per_s > 0.0 && std::isfinite(config.parameter_force_rate_n_per_s),
                   "PhysicsConfig.parameter_force_rate_n_per_s must be > 0");
  MMT_THROW_UNLESS(config.floor_friction >= 0.0 && std::isfinite(config.floor_friction),
                   "PhysicsConfig.floor_friction must be >= 0");
  MMT_THROW_UNLESS(config.floor_half_extent_m > 0.0 && std::isfinite(config.floor_half_extent_m),
                   "PhysicsConfig.floor_half_extent_m must be > 0");
  MMT_THROW_UNLESS(config.max_bodies >= 1, "PhysicsConfig.max_bodies must be >= 1");
  install_counting_allocator();

  Impl& w = *impl_;
  w.blend = 1.0 - std::exp(-config.step_s / config.correction_time_constant_s);
  w.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.collision_config.get());
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  w.solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  w.world = std::make_unique<ReservingWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(),
                                             w.collision_config.get());
  w.world->setGravity(btVector3(0, 0, static_cast<btScalar>(config.gravity)));
  // The floor is static and tracked bodies never deactivate, so only active objects need new AABBs.
  w.world->setForceUpdateAllAabbs(false);
  w.world->reserve(config.max_bodies);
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

// Bullet puts a hull's collision margin outside its points: the hull is shrunk by it first (each face moved in
// along its normal), so that the surface the proxy meets is the points' hull, as a box's is its edges.
const double kHullMargin = PhysicsConfig{}.collision_margin_m;

std::unique_ptr<btConvexHullShape> hull_shape(const std::vector<Eigen::Vector3d>& points) {
  btConvexHullComputer shrunk;
  // Clamped to half the distance from the centre to the nearest face: a thin part keeps a volume.
  if (shrunk.compute(points.front().data(), static_cast<int>(sizeof(Eigen::Vector3d)), static_cast<int>(points.size()),
                     kHullMargin, 0.5) < 0.0 || shrunk.vertices.size() < 4)
    throw ConfigError("prepare_hull: the hull points enclose too little volume to model");
  auto shape = std::make_unique<btConvexHullShape>();
  for (int i = 0; i < shrunk.vertices.size(); ++i) shape->addPoint(shrunk.vertices[i], false);
  shape->recalcLocalAabb();
  shape->setMargin(static_cast<btScalar>(kHullMargin));
  return shape;
}
}  // namespace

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
  if (hulls.empty()) impl->shapes.push_back(std::make_unique<btBoxShape>(to_bt(0.5 * size_m)));
  for (const auto& hull : hulls) impl->shapes.push_back(hull_shape(hull));
  impl->hull = !hulls.empty();
  impl->motion_state = std::make_unique<btDefaultMotionState>(to_bt(impl->pose));
  for (std::size_t k = 0; k < impl->shapes.size(); ++k) {
    // Kinematic: zero inverse mass, moved only through its motion state.
    btRigidBody::btRigidBodyConstructionInfo info(0, impl->motion_state.get(), impl->shapes[k].get());
    info.m_friction = static_cast<btScalar>(friction);
    info.m_restitution = static_cast<btScalar>(restitution);
    auto& body = impl->bodies.emplace_back(std::make_unique<btRigidBody>(info));
    body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    body->setActivationState(DISABLE_DEACTIVATION);
    body->setUserIndex(static_cast<int>(object_id));
    body->setUserIndex2(impl->shapes.size() > 1 ? static_cast<int>(k) : -1);  // its part of a compound
  }
  return std::unique_ptr<PreparedBody>(new PreparedBody(std::move(impl)));
}

const char* PhysicsWorld::refusal(const PreparedBody* body) const noexcept {
  if (body == nullptr) return "PhysicsWorld::add: null body";
  if (body_count() >= config_.max_bodies) return "PhysicsWorld::add: world is full (PhysicsConfig.max_bodies)";
  if (find(body->object_id()) >= 0) return "PhysicsWorld::add: duplicate object_id";
  if (!(body->impl_->size.minCoeff() > 2.0 * config_.collision_margin_m))
    return "PhysicsWorld::add: box edges must exceed twice the collision margin";
  if (body->impl_->hull && config_.collision_margin_m != kHullMargin)
    return "PhysicsWorld::add: hulls are prepared for the default collision margin (PhysicsConfig)";
  return nullptr;
}

int PhysicsWorld::add(std::unique_ptr<PreparedBody> body) {
  if (const char* why = refusal(body.get())) throw ConfigError(why);
  Impl& w = *impl_;
  PreparedBody::Impl& b = *body->impl_;
  for (auto& shape : b.shapes) shape->setMargin(static_cast<btScalar>(config_.collision_margin_m));
  for (auto& part : b.bodies) w.world->addRigidBody(part.get());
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

bool PhysicsWorld::set_target(int index, const Pose& target, const Eigen::Vector3d& linear_velocity,
                              const Eigen::Vector3d& angular_velocity, double age_s) {
  PreparedBody::Impl& b = impl_->body(index);
  if (!(valid_pose(target) && finite(linear_velocity) && finite(angular_velocity) && std::isfinite(age_s)))
    return false;
  const double age = std::max(0.0, age_s);
  const double ahead = std::min(age, config_.max_extrapolation_s);  // the pose as it is now, not at capture
  b.target.position = target.position + linear_velocity * ahead;
  b.target.orientation = (rotation_increment(angular_velocity, ahead) * target.orientation.normalized()).normalized();
  b.linear_velocity = linear_velocity;
  b.angular_velocity = angular_velocity;
  b.has_target = true;
  b.target_age_s = age;
  return true;
}

double PhysicsWorld::correction_shift_m(int index) const { return impl_->body(index).correction_shift_m; }

void PhysicsWorld::set_pushable(bool pushable) { config_.pushable = pushable; }

void PhysicsWorld::hold(int index) {
  PreparedBody::Impl& b = impl_->body(index);
  b.target = b.pose;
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

namespace {
// Where the body-fixed point c goes when the body moves from pose a to pose b.
Eigen::Vector3d moved_point(const Pose& a, const Pose& b, const Eigen::Vector3d& c) {
  return b.position + b.orientation * (a.orientation.conjugate() * (c - a.position));
}
}  // namespace


// Learned parameters enter by a linear path from the old to the new values, at a pace that keeps the friction
// force μ·m·g changing by at most rate·dt per step: its slope along the path is bounded by
// g·(|Δμ|·max m + max μ·|Δm|), so the felt force of a sliding push cannot step however large the update.
void PreparedBody::Impl::ramp_parameters(double g, double dt, double rate_n_per_s) {
  if (progress >= 1.0) return;
  const double dmu = std::abs(to_friction - from_friction), dm = std::abs(to_mass_kg - from_mass_kg);
  const double slope = g * (dmu * std::max(from_mass_kg, to_mass_kg) + std::max(from_friction, to_friction) * dm);
  progress = slope > 0.0 ? std::min(1.0, progress + rate_n_per_s * dt / slope) : 1.0;
  friction = from_friction + progress * (to_friction - from_friction);
  mass_kg = from_mass_kg + progress * (to_mass_kg - from_mass_kg);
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

int PhysicsWorld::step() {
  Impl& w = *impl_;
  const double dt = config_.step_s;
  const double g = std::abs(config_.gravity);
  for (auto& body : w.bodies) {
    PreparedBody::Impl& b = *body->impl_;
    b.previous_pose = b.pose;
    const bool touched = b.touched;
    b.touched = false;
    if (b.has_target) {
      // 1. Dead-reckon the target and carry the body along with it (steady motion has no lag); after
      //    max_extrapolation_s without a pose the body freezes instead of drifting away.
      if (b.target_age_s < config_.max_extrapolation_s) {
        const Eigen::Quaterniond dq = rotation_increment(b.angular_velocity, dt);
        b.target.position += b.linear_velocity * dt;
        b.target.orientation = (dq * b.target.orientation).normalized();
        b.pose.position += b.linear_velocity * dt;
        b.pose.orientation = (dq * b.pose.orientation).normalized();
      }
      b.target_age_s += dt;
      // 2. Remove a fixed fraction of the remaining error; in contact, no faster than the touched point may move.
      double fraction = w.blend;
      Pose next;
      next.position = b.pose.position + fraction * (b.target.position - b.pose.position);
      next.orientation = b.pose.orientation.slerp(fraction, b.target.orientation).normalized();
      if (touched) {
        const double moved = (moved_point(b.pose, next, b.force_point) - b.force_point).norm();
        const double allowed = config_.contact_correction_speed_m_s * dt;
        if (moved > allowed) {
          fraction *= allowed / moved;  // the blend's motion is linear in the fraction for such small steps
          next.position = b.pose.position + fraction * (b.target.position - b.pose.position);
          next.orientation = b.pose.orientation.slerp(fraction, b.target.orientation).normalized();
        }
      }
      b.correction_shift_m = touched ? (moved_point(b.pose, next, b.force_point) - b.force_point).norm() : 0.0;
      b.pose = next;
    }
    b.ramp_parameters(g, dt, config_.parameter_force_rate_n_per_s);
    // 3. Quasi-static pushing on the floor: only force beyond static friction moves the box.
    if (touched && config_.pushable) {
      const Eigen::Vector2d tangential = b.force.head<2>();
      const double load = b.mass_kg * g + std::max(0.0, -b.force.z());
      const double excess = tangential.norm() - b.friction * config_.floor_friction * load;
      if (excess > 0.0) {
        Eigen::Vector3d push = Eigen::Vector3d::Zero();
        push.head<2>() = tangential.normalized() * (excess / config_.push_damping_n_s_per_m * dt);
        b.pose.position += push;
        b.target.position += push;
      }
    }
    // Bullet reads a kinematic body's motion state in saveKinematicState() and derives its velocities from the
    // previous interpolation transform, so transform, interpolation transform and velocities stay consistent.
    b.motion_state->setWorldTransform(to_bt(b.pose));
  }
  const auto h = static_cast<btScalar>(dt);
  const int substeps = w.world->stepSimulation(h, 1, h);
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
  MMT_THROW_UNLESS(radius > 0.0, "sweep_sphere: radius must be > 0");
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
  MMT_THROW_UNLESS(radius > 0.0, "sweep_sphere_all: radius must be > 0");
  if (out.empty() || (to - from).squaredNorm() < 1e-24) return 0;
  Impl& w = *impl_;
  w.query_sphere->setUnscaledRadius(static_cast<btScalar>(radius));
  AllSweep cb(ignore, out);
  w.world->convexSweepTest(w.query_sphere.get(), translation(from), translation(to), cb);
  return cb.count();
}

Penetration PhysicsWorld::penetration(double radius, const Eigen::Vector3d& center) const {
  MMT_THROW_UNLESS(radius > 0.0, "penetration: radius must be > 0");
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

std::uint64_t PhysicsWorld::bullet_allocation_count() {
  return g_bullet_allocations.load(std::memory_order_relaxed);
}

}  // namespace mmt::master
