#include "domains/controlled/sim/remote_world.hpp"

#include <btBulletDynamicsCommon.h>

#include <cmath>

#include "common/bullet/convert.hpp"
#include "common/bullet/solver.hpp"
#include "common/error.hpp"

namespace mmt::controlled {
namespace {

constexpr int kFloorId = 0;
constexpr int kToolId = -2;  // the tool's own user index: never reported as a contact

using bullet::from_bt;
using bullet::to_bt;

struct Body {
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
};

}  // namespace

Pose WorldSnapshot::box(int i) const {
  const auto& b = box_pose[static_cast<std::size_t>(i)];
  Pose p;
  p.position = {b[0], b[1], b[2]};
  p.orientation = Eigen::Quaterniond(b[3], b[4], b[5], b[6]).normalized();
  return p;
}

struct RemoteWorld::Impl {
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;
  Body floor, tool;
  std::vector<Body> boxes;
  std::vector<Eigen::Vector3d> sizes;

  ~Impl() {
    if (!world) return;
    for (auto& b : boxes) world->removeRigidBody(b.body.get());
    if (tool.body) world->removeRigidBody(tool.body.get());
    if (floor.body) world->removeRigidBody(floor.body.get());
  }

  Body make(std::unique_ptr<btCollisionShape> shape, double mass, const Pose& pose, double friction, int id) {
    Body b;
    b.shape = std::move(shape);
    btVector3 inertia(0, 0, 0);
    if (mass > 0) b.shape->calculateLocalInertia(mass, inertia);
    b.motion = std::make_unique<btDefaultMotionState>(to_bt(pose));
    btRigidBody::btRigidBodyConstructionInfo info(mass, b.motion.get(), b.shape.get(), inertia);
    info.m_friction = friction;
    info.m_restitution = 0.0;
    b.body = std::make_unique<btRigidBody>(info);
    b.body->setUserIndex(id);
    b.body->setActivationState(DISABLE_DEACTIVATION);  // a box at rest must still feel the first touch
    world->addRigidBody(b.body.get());
    return b;
  }
};

RemoteWorld::RemoteWorld(const RemoteWorldConfig& config, const std::vector<RemoteBox>& boxes)
    : config_(config), impl_(std::make_unique<Impl>()) {
  MMT_THROW_UNLESS(config.step_s > 0.0 && std::isfinite(config.step_s), "RemoteWorldConfig.step_s must be > 0");
  MMT_THROW_UNLESS(config.tool_radius_m > 0.0 && config.tool_mass_kg > 0.0,
                   "RemoteWorldConfig: tool radius and mass must be > 0");
  MMT_THROW_UNLESS(config.contact_stiffness_n_per_m > 0.0 && config.contact_damping_n_s_per_m >= 0.0 &&
                       config.force_sensor_hz > 0.0,
                   "RemoteWorldConfig: contact stiffness and sensor bandwidth must be > 0");
  MMT_THROW_UNLESS(static_cast<int>(boxes.size()) <= WorldSnapshot::kMaxBoxes, "RemoteWorld: at most 8 boxes");
  Impl& w = *impl_;
  w.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.collision_config.get());
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  w.solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  w.world = std::make_unique<btDiscreteDynamicsWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(),
                                                      w.collision_config.get());
  w.world->setGravity(btVector3(0, 0, config.gravity));
  bullet::use_holding_friction(w.world->getSolverInfo());

  // Friction combines as the product (Bullet's rule): the floor is 1, so a box's friction is the box–floor μ;
  // the tool is frictionless (a polished sphere), so it pushes along the contact normal only.
  Pose floor_pose;
  floor_pose.position = {0, 0, -0.05};
  auto floor_shape = std::make_unique<btBoxShape>(btVector3(5.0, 5.0, 0.05));
  floor_shape->setMargin(config.margin_m);
  w.floor = w.make(std::move(floor_shape), 0.0, floor_pose, 1.0, kFloorId);

  for (const RemoteBox& b : boxes) {
    MMT_THROW_UNLESS(b.id >= 1 && b.mass_kg > 0.0 && b.friction >= 0.0 && b.size_m.minCoeff() > 4 * config.margin_m,
                     "RemoteWorld: a box needs id >= 1, mass > 0, friction >= 0 and edges above 4 margins");
    auto shape = std::make_unique<btBoxShape>(to_bt(0.5 * b.size_m));
    shape->setMargin(config.margin_m);
    w.boxes.push_back(w.make(std::move(shape), b.mass_kg, b.pose, b.friction, static_cast<int>(b.id)));
    w.sizes.push_back(b.size_m);
  }
  Pose tool_pose;
  tool_pose.position = config.tool_start_m;
  auto sphere = std::make_unique<btSphereShape>(config.tool_radius_m);
  w.tool = w.make(std::move(sphere), config.tool_mass_kg, tool_pose, 0.0, kToolId);
  w.tool.body->setGravity(btVector3(0, 0, 0));
  w.tool.body->setContactStiffnessAndDamping(config.contact_stiffness_n_per_m, config.contact_damping_n_s_per_m);
  w.tool.body->setAngularFactor(0.0);
  w.tool.body->setCcdMotionThreshold(static_cast<btScalar>(config.tool_radius_m));
  w.tool.body->setCcdSweptSphereRadius(static_cast<btScalar>(0.8 * config.tool_radius_m));
  tool_.position = config.tool_start_m;
  publish_snapshot();
}

RemoteWorld::~RemoteWorld() = default;

int RemoteWorld::box_count() const { return static_cast<int>(impl_->boxes.size()); }

std::uint32_t RemoteWorld::box_id(int i) const {
  return static_cast<std::uint32_t>(impl_->boxes.at(static_cast<std::size_t>(i)).body->getUserIndex());
}

Pose RemoteWorld::box_pose(int i) const {
  btTransform t;
  impl_->boxes.at(static_cast<std::size_t>(i)).motion->getWorldTransform(t);
  return from_bt(t);
}

void RemoteWorld::step(const Eigen::Vector3d& actuation_n) {
  Impl& w = *impl_;
  btRigidBody& tool = *w.tool.body;
  tool.clearForces();
  if (actuation_n.allFinite()) tool.applyCentralForce(to_bt(actuation_n));
  w.world->stepSimulation(config_.step_s, 1, config_.step_s);
  ++steps_;
  measure_contacts();
  publish_snapshot();
}

// The environment's force on the tool: the normal impulses of the step's contact points over the step.
void RemoteWorld::measure_contacts() {
  Impl& w = *impl_;
  const btRigidBody* tool = w.tool.body.get();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  int contact = -1;
  double strongest = 0.0;
  const int manifolds = w.dispatcher->getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* pm = w.dispatcher->getManifoldByIndexInternal(m);
    const bool tool_is_a = pm->getBody0() == tool;
    if (!tool_is_a && pm->getBody1() != tool) continue;
    const btCollisionObject* other = tool_is_a ? pm->getBody1() : pm->getBody0();
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int k = 0; k < pm->getNumContacts(); ++k) {
      const btManifoldPoint& p = pm->getContactPoint(k);
      // normalWorldOnB points from B toward A; the solver pushes A along it.
      const Eigen::Vector3d n = from_bt(p.m_normalWorldOnB) * (tool_is_a ? 1.0 : -1.0);
      f += n * (p.getAppliedImpulse() / config_.step_s);
    }
    force += f;
    if (f.norm() > strongest) {
      strongest = f.norm();
      contact = other->getUserIndex();
    }
  }
  btTransform t;
  w.tool.motion->getWorldTransform(t);
  tool_.position = from_bt(t.getOrigin());
  tool_.velocity = from_bt(tool->getLinearVelocity());
  // The sensor's own bandwidth: a first-order low-pass at force_sensor_hz.
  const double a = 1.0 - std::exp(-2.0 * M_PI * config_.force_sensor_hz * config_.step_s);
  tool_.contact_force += a * (force - tool_.contact_force);
  tool_.contact_id = strongest > 0.0 ? contact : -1;
}

void RemoteWorld::publish_snapshot() {
  WorldSnapshot s;
  s.boxes = box_count();
  for (int i = 0; i < s.boxes; ++i) {
    const Pose p = box_pose(i);
    const auto k = static_cast<std::size_t>(i);
    s.box_pose[k] = {p.position.x(), p.position.y(), p.position.z(), p.orientation.w(), p.orientation.x(),
                     p.orientation.y(), p.orientation.z()};
    const Eigen::Vector3d& e = impl_->sizes[k];
    s.box_size[k] = {e.x(), e.y(), e.z()};
  }
  s.tool = {tool_.position.x(), tool_.position.y(), tool_.position.z()};
  s.tool_radius_m = config_.tool_radius_m;
  snapshot_.store(s);
}

WorldSnapshot RemoteWorld::snapshot() const { return snapshot_.load().value_or(WorldSnapshot{}); }

}  // namespace mmt::controlled
