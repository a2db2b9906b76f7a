// The controlled node's teleoperation wiring: the remote world and the slave's priors made from the command line,
// the live view the synthetic source renders, and the learned parameters re-announced on mmt/objects.
#include "domains/controlled/node/teleop.hpp"

#include <algorithm>
#include <cmath>

#include "common/log.hpp"
#include "domains/controlled/node/wire.hpp"
#include "domains/controlled/sim/mesh_raycaster.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"

namespace mmt::controlled::node {

namespace {

constexpr double kPushedGapM = 0.04;  // between the first object and the second, along the push (+x)
// Where the objects after the second stand (floor x, y in m, yaw in deg): beside the push's line, apart from one
// another, in the camera's view and within the master's default reach (±0.15 m), so the push script can be aimed
// at any of them (--sim-target) from −x. The fourth is turned half round: an L bracket there shows −x its inner
// corner (its open side), which a push along +x meets.
constexpr double kBesideSlots[3][3] = {{-0.08, 0.12, 0.0}, {0.08, 0.13, 180.0}, {0.0, -0.17, 0.0}};

// Where the master's operator rests before a push script starts (the default workspace's centre, environment
// frame: above the origin), and how far the first object keeps from it: the slave's tool goes there first, and
// would strike an object it is inside.
constexpr double kRestHeightM = 0.075;
constexpr double kRestClearanceM = 0.02;  // in front of it
constexpr double kRestAboveM = 0.01;      // below it: the tool's radius and some
// The push script's reach along x (the default workspace's ±0.05 m times its scale 3) and the gap it starts a
// push from, before the face (environment frame, m).
constexpr double kReachM = 0.15;
constexpr double kPushStartGapM = 0.02;
constexpr double kToolParkHeightM = 0.25;  // above every object the scene holds

// How the object rests before its yaw: upright, or on its side (its z axis turned onto −y: a can lying along y
// rolls under a push along x).
Eigen::Quaterniond rest_orientation(const ObjectEntry& e) {
  if (!e.on_side) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitX()));
}

// The object's bounds in its frame turned as it rests (its own frame's origin stays the origin), m.
Eigen::AlignedBox3d resting_bounds(const ObjectEntry& e) {
  const Eigen::Vector3d h = 0.5 * e.dimensions_m;
  if (!e.geometry) return {-h, h};
  const Eigen::Quaterniond r = rest_orientation(e);
  Eigen::AlignedBox3d b;
  for (const Eigen::Vector3d& v : e.geometry->vertices) b.extend(r * v);
  return b;
}

// The height of the object's top when it rests on the floor, m.
double top(const ObjectEntry& e) { return resting_bounds(e).sizes().z(); }

// The object's frame resting on the floor at (x, y) turned by yaw about the floor normal.
Pose resting(const ObjectEntry& e, double x, double y, double yaw_deg) {
  Pose p;
  p.position = {x, y, -resting_bounds(e).min().z()};
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ())) *
                  rest_orientation(e);
  return p;
}

// The object's extent along x from its frame as it rests: (back, front), m.
std::pair<double, double> x_extent(const ObjectEntry& e) {
  const Eigen::AlignedBox3d b = resting_bounds(e);
  return {b.min().x(), b.max().x()};
}

// Where the first object stands along x. Lower than the operator's rest point: at the origin, under it. Taller:
// in front of it (−x), unless the push, which starts from its −x face, could not be reached from there (the
// cracker box, 21 cm long, was never touched): then behind it (+x), its −x face just past the rest point.
double first_object_x(const ObjectEntry& e) {
  if (top(e) < kRestHeightM - kRestAboveM) return 0.0;
  const auto [back, front] = x_extent(e);
  const double in_front = -front - kRestClearanceM;
  if (in_front + back - kPushStartGapM >= -kReachM) return in_front;
  return -back + kRestClearanceM;
}

}  // namespace

std::vector<ObjectEntry> teleop_objects(const ControlledConfig& c) {
  std::vector<ObjectEntry> all{c.object_entry};
  all.insert(all.end(), c.more_objects.begin(), c.more_objects.end());
  return all;
}

std::vector<Pose> teleop_layout(const std::vector<ObjectEntry>& objects) {
  std::vector<Pose> poses;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    if (k == 0) {  // at the origin; one taller than the operator's rest point stands clear of it
      poses.push_back(resting(objects[0], first_object_x(objects[0]), 0.0, 0.0));
    } else if (k == 1) {  // its back kPushedGapM ahead of the first's front
      const double x = poses[0].position.x() + x_extent(objects[0]).second + kPushedGapM - x_extent(objects[1]).first;
      poses.push_back(resting(objects[1], x, 0.0, 0.0));
    } else {
      const auto& slot = kBesideSlots[std::min<std::size_t>(k - 2, 2)];
      poses.push_back(resting(objects[k], slot[0], slot[1], slot[2]));
    }
  }
  return poses;
}

std::unique_ptr<RemoteWorld> make_remote_world(const ControlledConfig& c) {
  if (c.synthetic.scenario != Scenario::Teleop || c.source != "synthetic") return nullptr;
  const std::vector<ObjectEntry> entries = teleop_objects(c);
  const std::vector<Pose> poses = teleop_layout(entries);
  std::vector<RemoteObject> objects;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const ObjectEntry& e = entries[k];
    RemoteObject o;
    o.id = kObjectId + static_cast<std::uint32_t>(k);
    o.size_m = e.dimensions_m;
    // A mesh as the master models it (the same decomposition, sensing/convex_parts.hpp).
    if (e.geometry) o.parts = convex_parts(*e.geometry, kMaxHullPoints, kMaxParts).parts;
    o.mass_kg = e.mass_kg * c.world_mass_scale;
    o.friction = c.world_friction >= 0.0 ? c.world_friction : e.friction;
    o.pose = poses[k];
    objects.push_back(std::move(o));
  }
  RemoteWorldConfig wc;
  wc.tool_radius_m = c.tool_radius_m;
  wc.tool_mass_kg = c.slave_config.impedance.tool_mass_kg;
  wc.step_s = 1.0 / c.slave_config.rate_hz;
  // Parked above the operator's rest point, which the slave goes to first: straight down, past nothing (a path
  // from the side would cross a tall first object).
  wc.tool_start_m = {0.0, 0.0, kToolParkHeightM};
  return std::make_unique<RemoteWorld>(wc, objects);
}

SlaveConfig slave_config(const ControlledConfig& c) {
  SlaveConfig sc = c.slave_config;
  sc.priors.clear();
  for (const ObjectEntry& e : teleop_objects(c)) {  // the library's values of each object of the world
    FrictionMassConfig prior;
    prior.prior_friction = e.friction;
    prior.prior_mass_kg = e.mass_kg;
    sc.priors.push_back(prior);
  }
  return sc;
}

SyntheticSource::LiveWorld live_view(const ControlledConfig& c, const RemoteWorld* world, bool with_tool) {
  if (!world) return {};
  // Each object's shape, made once: a box's edges, or the mesh's ray caster.
  std::vector<SyntheticScene::LiveObject> shapes;
  for (const ObjectEntry& e : teleop_objects(c))
    shapes.push_back({Pose{}, e.dimensions_m, e.geometry ? std::make_shared<MeshRaycaster>(*e.geometry) : nullptr});
  return [world, with_tool, shapes] {
    const WorldSnapshot s = world->snapshot();
    SyntheticScene::LiveWorld live;
    live.objects = shapes;
    for (int i = 0; i < s.objects && i < static_cast<int>(shapes.size()); ++i)
      live.objects[static_cast<std::size_t>(i)].pose = s.object(i);
    if (with_tool) live.tool = s.tool_position();
    live.tool_radius_m = s.tool_radius_m;
    return live;
  };
}

void arm_deadbands(TrackedScene& st, const RemoteWorld& world, const DeadbandConfig& config) {
  for (int k = 0; k < world.object_count() && k < static_cast<int>(st.tracks.size()); ++k) {
    const ObjectEntry& e = st.set->tracks()[static_cast<std::size_t>(k)].entry;
    st.tracks[static_cast<std::size_t>(k)].deadband.emplace(config, e.friction, e.mass_kg);
  }
}

void publish_model_updates(TrackedScene& st, const Slave& slave, Writers& out) {
  for (std::size_t k = 0; k < st.tracks.size(); ++k) {
    NodeTrack& n = st.tracks[k];
    const Track& t = st.set->tracks()[k];
    if (!n.deadband) continue;
    const std::optional<SlaveEstimate> e = slave.estimate(static_cast<int>(k));
    if (!e || e->parameters.samples == n.offered_samples) continue;
    n.offered_samples = e->parameters.samples;
    if (!n.deadband->offer(e->parameters)) continue;
    ++n.model_revision;
    if (n.deadband->sent_split() && n.split_revision == 0) n.split_revision = n.model_revision;
    out.objects->write(descriptor(t, n, st.sensor_in_env));
    log::info("object %u: learned friction %.3f (confidence %.2f), mass %.3f kg (%.2f); model revision %u sent",
              t.id, e->parameters.friction, e->parameters.friction_confidence, e->parameters.mass_kg,
              e->parameters.mass_confidence, n.model_revision);
  }
}

}  // namespace mmt::controlled::node
