// The controlled node's teleoperation wiring: the remote world and the slave's priors made from the command line,
// the live view the synthetic source renders, and the learned parameters re-announced on mmt/objects.
#include "domains/controlled/node/teleop.hpp"

#include "common/log.hpp"
#include "domains/controlled/node/wire.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"

namespace mmt::controlled::node {

std::unique_ptr<RemoteWorld> make_remote_world(const ControlledConfig& c) {
  if (c.synthetic.scenario != Scenario::Teleop || c.source != "synthetic") return nullptr;
  RemoteBox box;
  box.id = kObjectId;
  box.size_m = c.box_size_m;
  box.mass_kg = c.object_entry.mass_kg * c.world_mass_scale;
  box.friction = c.world_friction >= 0.0 ? c.world_friction : c.object_entry.friction;
  box.pose = SyntheticScene(c.synthetic).box_in_world(0.0);
  RemoteWorldConfig wc;
  wc.tool_radius_m = c.tool_radius_m;
  wc.tool_mass_kg = c.slave_config.impedance.tool_mass_kg;
  wc.step_s = 1.0 / c.slave_config.rate_hz;
  return std::make_unique<RemoteWorld>(wc, std::vector<RemoteBox>{box});
}

SlaveConfig slave_config(const ControlledConfig& c) {
  SlaveConfig sc = c.slave_config;
  sc.priors.clear();
  FrictionMassConfig prior;
  prior.prior_friction = c.object_entry.friction;
  prior.prior_mass_kg = c.object_entry.mass_kg;
  sc.priors.push_back(prior);
  return sc;
}

SyntheticSource::LiveWorld live_view(const RemoteWorld* world, bool with_tool) {
  if (!world) return {};
  return [world, with_tool] {
    const WorldSnapshot s = world->snapshot();
    SyntheticScene::LiveWorld live;
    for (int i = 0; i < s.boxes; ++i) {
      const auto& e = s.box_size[static_cast<std::size_t>(i)];
      live.boxes.emplace_back(s.box(i), Eigen::Vector3d(e[0], e[1], e[2]));
    }
    if (with_tool) live.tool = s.tool_position();
    live.tool_radius_m = s.tool_radius_m;
    return live;
  };
}

void arm_deadbands(TrackedScene& st, const RemoteWorld& world, const DeadbandConfig& config) {
  for (int k = 0; k < world.box_count() && k < static_cast<int>(st.tracks.size()); ++k) {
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
