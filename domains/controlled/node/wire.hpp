#pragma once
// The controlled node's IDL mapping (internal to mmt::controlled): the samples it writes, made from its tracks and
// its source. What the master reads back the same way (vectors, poses, symmetry, convex parts) is in
// common/dds/convert.hpp.
#include <cstdint>

#include "domains/controlled/node/tracked_scene.hpp"
#include "domains/controlled/sensing/source.hpp"
#include "mmt_types.h"

namespace mmt::controlled::node {

//! One mmt/poses (or mmt/ground_truth) sample, environment frame, stamped with the wall clock now.
mmt::msg::ObjectPose make_pose_sample(std::uint32_t object_id, std::uint64_t seq, Nanos capture_ns, const Pose& pose,
                                      const Eigen::Vector3d& v, const Eigen::Vector3d& w, double quality);

//! One mmt/objects instance: the library's parameters at revision 0, the latest sent estimate after.
mmt::msg::ObjectDescriptor descriptor(const Track& t, const NodeTrack& n, const Pose& sensor_in_env);

//! The mmt/scene instance: the source, its intrinsics, the floor and the environment frame.
mmt::msg::SceneInfo scene_info(const FrameSource& source, const Plane& floor_in_sensor, const Pose& sensor_in_env);

}  // namespace mmt::controlled::node
