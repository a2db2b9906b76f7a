#pragma once
// The controlled node's start-up (internal to mmt::controlled): stage 1, the environment frame and each object's
// first pose from the first frame; stage 2, the announcement on mmt/scene and mmt/objects.
#include "domains/controlled/node/controlled_node.hpp"
#include "domains/controlled/node/tracked_scene.hpp"

namespace mmt::controlled::node {

//! Stage 1: the floor (RANSAC) fixes the environment frame; each object's first pose comes from detection, or
//! from the source's truth only with --init truth (evaluation runs).
TrackedScene initial_poses(const ControlledConfig& c, FrameSource& source, Preprocessor& pre);

//! Stage 2: mmt/scene and one mmt/objects instance per tracked object (reliable, transient-local).
void announce(const FrameSource& source, const Preprocessor& pre, const TrackedScene& st, Writers& out);

//! The start-up's log line: the floor found, and what is tracked with which tracker (first pose from where).
void log_start(const Preprocessor& pre, const TrackedScene& st);

}  // namespace mmt::controlled::node
