#include "domains/controlled/sim/remote_world.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>

#include "common/bullet/convert.hpp"
#include "common/bullet/hull.hpp"
#include "common/bullet/mass_properties.hpp"
#include "common/bullet/reserved_world.hpp"
#include "common/bullet/solver.hpp"
#include "common/error.hpp"

namespace mmt::controlled {
namespace {

constexpr int kFloorId = 0;
constexpr int kToolId = -2;  // the tool's own user index: never reported as a contact

using bullet::from_bt;
using bullet::to_bt;

struct Body {
  std::vector<std::unique_ptr<btCollisionShape>> children;  // a compound's parts (before `shape`, which holds them)
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  Pose principal;  // the body's frame (centre of mass, principal axes) in the object's frame
};

}  // namespace

Pose WorldSnapshot::object(int i) const {
  const auto& b = object_pose[static_cast<std::size_t>(i)];
  Pose p;
  p.position = {b[0], b[1], b[2]};
  p.orientation = Eigen::Quaterniond(b[3], b[4], b[5], b[6]).normalized();
  return p;
}

struct RemoteWorld::Impl {
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<bullet::ReservingSolver> solver;
  std::unique_ptr<bullet::ReservingWorld> world;
  Body floor, tool;
  std::vector<Body> objects;

  ~Impl() {
    if (!world) return;
    for (auto& b : objects) world->removeRigidBody(b.body.get());
    if (tool.body) world->removeRigidBody(tool.body.get());
    if (floor.body) world->removeRigidBody(floor.body.get());
  }

  // A body of `shape` whose frame is `principal` in the object's frame (inertia per kg along its axes).
  void make(Body& b, double mass, const Eigen::Vector3d& inertia_per_kg, const Pose& pose, double friction, int id) {
    b.motion = std::make_unique<btDefaultMotionState>(to_bt(pose * b.principal));
    btRigidBody::btRigidBodyConstructionInfo info(mass, b.motion.get(), b.shape.get(), to_bt(mass * inertia_per_kg));
    info.m_friction = friction;
    info.m_restitution = 0.0;
    b.body = std::make_unique<btRigidBody>(info);
    b.body->setUserIndex(id);
    b.body->setActivationState(DISABLE_DEACTIVATION);  // an object at rest must still feel the first touch
    world->addRigidBody(b.body.get());
  }

  // The object's shape in its principal frame: a box, a hull, or a compound of hulls.
  Body object_body(const RemoteObject& o, double margin_m, Eigen::Vector3d& inertia_per_kg) const {
    Body b;
    const bullet::MassProperties mp =
        o.parts.empty() ? bullet::box_mass_properties(o.size_m) : bullet::hull_mass_properties(o.parts);
    b.principal = mp.principal;
    inertia_per_kg = mp.inertia_per_kg;
    if (o.parts.empty()) {
      b.shape = std::make_unique<btBoxShape>(to_bt(0.5 * o.size_m));
      b.shape->setMargin(margin_m);
      return b;
    }
    std::vector<std::unique_ptr<btCollisionShape>> hulls;
    for (const auto& part : o.parts) {
      std::vector<Eigen::Vector3d> q = part;
      for (auto& p : q) p = mp.principal.orientation.conjugate() * (p - mp.principal.position);
      std::unique_ptr<btConvexHullShape> hull = bullet::shrunk_hull_shape(q, margin_m);
      MMT_THROW_UNLESS(hull != nullptr, "RemoteWorld: a convex part encloses too little volume to simulate");
      hulls.push_back(std::move(hull));
    }
    if (hulls.size() == 1) {
      b.shape = std::move(hulls.front());
      return b;
    }
    auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(hulls.size()));
    btTransform identity;
    identity.setIdentity();
    for (auto& h : hulls) compound->addChildShape(identity, h.get());
    b.children = std::move(hulls);
    b.shape = std::move(compound);
    return b;
  }
};

RemoteWorld::RemoteWorld(const RemoteWorldConfig& config, const std::vector<RemoteObject>& objects)
    : config_(config), impl_(std::make_unique<Impl>()) {
  MMT_THROW_UNLESS(config.step_s > 0.0 && std::isfinite(config.step_s), "RemoteWorldConfig.step_s must be > 0");
  MMT_THROW_UNLESS(config.tool_radius_m > 0.0 && config.tool_mass_kg > 0.0,
                   "RemoteWorldConfig: tool radius and mass must be > 0");
  MMT_THROW_UNLESS(config.contact_stiffness_n_per_m > 0.0 && config.contact_damping_n_s_per_m >= 0.0 &&
                       config.force_sensor_hz > 0.0,
                   "RemoteWorldConfig: contact stiffness and sensor bandwidth must be > 0");
  MMT_THROW_UNLESS(static_cast<int>(objects.size()) <= WorldSnapshot::kMaxObjects, "RemoteWorld: at most 8 objects");
  Impl& w = *impl_;
  w.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.collision_config.get());
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  // Sized before the first step, as the master's model is: the slave's tick steps this world at 1 kHz.
  bullet::reserve_broadphase(*w.broadphase);
  std::size_t collision_objects = 2;  // the floor and the tool
  for (const RemoteObject& o : objects) collision_objects += std::max<std::size_t>(1, o.parts.size());
  w.solver = std::make_unique<bullet::ReservingSolver>();
  w.solver->reserve(static_cast<int>(collision_objects));
  w.world = std::make_unique<bullet::ReservingWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(),
                                                     w.collision_config.get());
  w.world->reserve(static_cast<int>(collision_objects));
  w.world->setGravity(btVector3(0, 0, config.gravity));
  bullet::use_holding_friction(w.world->getSolverInfo());

  // Friction combines as the product (Bullet's rule): the floor is 1, so an object's friction is the object–floor
  // μ (and between two objects the product of theirs); the tool is frictionless (a polished sphere: its
  // contact pushes along the contact normal only).
  Pose floor_pose;
  floor_pose.position = {0, 0, -0.05};
  w.floor.shape = std::make_unique<btBoxShape>(btVector3(5.0, 5.0, 0.05));
  w.floor.shape->setMargin(config.margin_m);
  w.make(w.floor, 0.0, Eigen::Vector3d::Zero(), floor_pose, 1.0, kFloorId);

  for (const RemoteObject& o : objects) {
    MMT_THROW_UNLESS(o.id >= 1 && o.mass_kg > 0.0 && o.friction >= 0.0 && o.size_m.minCoeff() > 4 * config.margin_m,
                     "RemoteWorld: an object needs id >= 1, mass > 0, friction >= 0 and edges above 4 margins");
    for (const auto& part : o.parts)
      MMT_THROW_UNLESS(part.size() >= 4, "RemoteWorld: a convex part needs at least 4 points");
    Eigen::Vector3d inertia_per_kg;
    Body& b = w.objects.emplace_back(w.object_body(o, config.margin_m, inertia_per_kg));
    w.make(b, o.mass_kg, inertia_per_kg, o.pose, o.friction, static_cast<int>(o.id));
  }
  Pose tool_pose;
  tool_pose.position = config.tool_start_m;
  w.tool.shape = std::make_unique<btSphereShape>(config.tool_radius_m);
  w.make(w.tool, config.tool_mass_kg, Eigen::Vector3d::Constant(0.4 * config.tool_radius_m * config.tool_radius_m),
         tool_pose, 0.0, kToolId);
  w.tool.body->setGravity(btVector3(0, 0, 0));
  w.tool.body->setAngularFactor(0.0);
  // Its contact is compliant (Bullet's soft contact, solved with the rest): see RemoteWorldConfig.
  w.tool.body->setContactStiffnessAndDamping(static_cast<btScalar>(config.contact_stiffness_n_per_m),
                                             static_cast<btScalar>(config.contact_damping_n_s_per_m));
  w.tool.body->setCcdMotionThreshold(static_cast<btScalar>(config.tool_radius_m));
  w.tool.body->setCcdSweptSphereRadius(static_cast<btScalar>(0.8 * config.tool_radius_m));
  tool_.position = config.tool_start_m;
  publish_snapshot();
}

RemoteWorld::~RemoteWorld() = default;

int RemoteWorld::object_count() const { return static_cast<int>(impl_->objects.size()); }

// The object index is an invariant of the caller (0 ≤ i < object_count()), not input: it aborts, never throws, so
// the slave's tick, which reads the poses every step, has no throwing call on it.
namespace {
const Body& body_at(const std::vector<Body>& objects, int i) {
  MMT_DEMAND(i >= 0 && i < static_cast<int>(objects.size()), "RemoteWorld: object index out of range");
  return objects[static_cast<std::size_t>(i)];
}
}  // namespace

std::uint32_t RemoteWorld::object_id(int i) const {
  return static_cast<std::uint32_t>(body_at(impl_->objects, i).body->getUserIndex());
}

Pose RemoteWorld::object_pose(int i) const {
  const Body& b = body_at(impl_->objects, i);
  btTransform t;
  b.motion->getWorldTransform(t);
  return from_bt(t) * b.principal.inverse();
}

void RemoteWorld::step(const Eigen::Vector3d& actuation_n) {
  Impl& w = *impl_;
  btRigidBody& tool = *w.tool.body;
  tool.clearForces();
  if (actuation_n.allFinite()) tool.applyCentralForce(to_bt(actuation_n));
  w.world->stepSimulation(config_.step_s, 1, config_.step_s);
  tool_contacts();
  ++steps_;
  measure_tool();
  publish_snapshot();
}

// The environment's force on the tool: the normal impulses of the step's contact points over the step, and what
// the strongest of them touched.
void RemoteWorld::tool_contacts() {
  Impl& w = *impl_;
  const btRigidBody* tool = w.tool.body.get();
  contact_force_.setZero();
  contact_id_ = -1;
  double strongest = 0.0;
  const int manifolds = w.dispatcher->getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* pm = w.dispatcher->getManifoldByIndexInternal(m);
    const bool tool_is_a = pm->getBody0() == tool;
    if (!tool_is_a && pm->getBody1() != tool) continue;
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int k = 0; k < pm->getNumContacts(); ++k) {
      const btManifoldPoint& p = pm->getContactPoint(k);
      // normalWorldOnB points from B toward A; the solver pushes A along it.
      const Eigen::Vector3d n = from_bt(p.m_normalWorldOnB) * (tool_is_a ? 1.0 : -1.0);
      f += n * (p.getAppliedImpulse() / config_.step_s);
    }
    contact_force_ += f;
    if (f.norm() > strongest) {
      strongest = f.norm();
      contact_id_ = (tool_is_a ? pm->getBody1() : pm->getBody0())->getUserIndex();
    }
  }
}

// The tool's kinematics after the step and its wrist sensor: the contact force it was pushed with, through the
// sensor's own bandwidth (a first-order low-pass at force_sensor_hz).
void RemoteWorld::measure_tool() {
  Impl& w = *impl_;
  btTransform t;
  w.tool.motion->getWorldTransform(t);
  tool_.position = from_bt(t.getOrigin());
  tool_.velocity = from_bt(w.tool.body->getLinearVelocity());
  const double a = 1.0 - std::exp(-2.0 * M_PI * config_.force_sensor_hz * config_.step_s);
  tool_.contact_force += a * (contact_force_ - tool_.contact_force);
  tool_.contact_id = contact_id_;
}

void RemoteWorld::publish_snapshot() {
  WorldSnapshot s;
  s.objects = object_count();
  for (int i = 0; i < s.objects; ++i) {
    const Pose p = object_pose(i);
    s.object_pose[static_cast<std::size_t>(i)] = {p.position.x(), p.position.y(), p.position.z(), p.orientation.w(),
                                                  p.orientation.x(), p.orientation.y(), p.orientation.z()};
  }
  s.tool = {tool_.position.x(), tool_.position.y(), tool_.position.z()};
  s.tool_radius_m = config_.tool_radius_m;
  snapshot_.store(s);
}

WorldSnapshot RemoteWorld::snapshot() const { return snapshot_.load().value_or(WorldSnapshot{}); }

}  // namespace mmt::controlled
