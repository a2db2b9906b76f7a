#pragma once
// The controlled node's teleoperation wiring (internal to mmt::controlled): the remote world of --scenario teleop,
// the slave's configuration, what the synthetic Kinect sees of that world, and the learned parameters the slave's
// estimation sends on to the master (through a perceptual deadband).
#include <memory>
#include <vector>

#include "domains/controlled/estimation/deadband.hpp"
#include "domains/controlled/node/controlled_node.hpp"
#include "domains/controlled/node/tracked_scene.hpp"
#include "domains/controlled/sim/remote_world.hpp"

namespace mmt::controlled::node {

//! The objects of --scenario teleop, in --object order (the first is pushed).
std::vector<ObjectEntry> teleop_objects(const ControlledConfig& c);

//! Where they rest at start (environment frame): the first at the origin square to x, to be pushed along +x; the
//! second on the push's line a few centimetres ahead of it, so the push drives the first into the second; the
//! others behind the push's line, apart.
std::vector<Pose> teleop_layout(const std::vector<ObjectEntry>& objects);

//! The remote world of --scenario teleop: each object (a box, a mesh's hull or convex parts) as a dynamic body
//! with the world's own parameters (nothing otherwise).
std::unique_ptr<RemoteWorld> make_remote_world(const ControlledConfig& c);

//! The slave's configuration with the estimator's priors: the library's values of each object of the world.
SlaveConfig slave_config(const ControlledConfig& c);

//! What the synthetic Kinect sees of the remote world now: its objects, and the tool when a slave holds one.
SyntheticSource::LiveWorld live_view(const ControlledConfig& c, const RemoteWorld* world, bool with_tool);

//! Estimation: the remote world's boxes are the first tracks, in order; each gets its deadband, starting from what
//! the master models now (the library's values).
void arm_deadbands(TrackedScene& st, const RemoteWorld& world, const DeadbandConfig& config);

//! Learned parameters: each new estimate passes the perceptual deadband; one that would be felt re-publishes the
//! object's descriptor with the next model revision (KEEP_LAST 1, transient-local: late joiners get the latest).
void publish_model_updates(TrackedScene& st, const Slave& slave, Writers& out);

}  // namespace mmt::controlled::node
