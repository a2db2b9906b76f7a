#pragma once
// What the controlled node's stages share (internal to mmt::controlled): the objects' ids and the IDL's bounds,
// a prepared frame as acquisition hands it to tracking, the node's side of each track, the tracked scene of the
// run and the node's DDS writers. The stages themselves live in their own files (startup, acquisition,
// tracking_step, report, teleop).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/histogram.hpp"
#include "domains/controlled/estimation/deadband.hpp"
#include "domains/controlled/sensing/convex_parts.hpp"
#include "domains/controlled/sensing/frame.hpp"
#include "domains/controlled/slave/contact_fusion.hpp"
#include "domains/controlled/slave/slave.hpp"
#include "domains/controlled/tracking/track_set.hpp"
#include "mmt_types.h"

namespace mmt::controlled::node {

constexpr std::uint32_t kObjectId = 1;
constexpr std::size_t kMaxHullPoints = 1024;  // the IDL's bounds on ObjectDescriptor.hull_points and .part_sizes
constexpr std::size_t kMaxParts = 16;
constexpr double kOtherObjectMarginM = 0.02;  // around another tracked box, points are that box's

//! One acquired frame after preprocessing, as the acquisition thread hands it to the tracking thread.
struct Prepared {
  std::uint64_t seq = 0;
  Nanos capture_ns = 0;
  Cloud::Ptr frame;   // the organized frame, for trackers' visibility tests
  Cloud::Ptr object;
  PixelWindow window;  // the image window `object` was preprocessed in; empty: the whole frame
  std::optional<Pose> truth_in_sensor;
  std::vector<Pose> more_truth_in_sensor;  // a live world's other objects (teleop), in order after the first
  std::optional<Slave::Reading> tool;  // the slave's tool at capture (its kinematics and its force sensor)
};

// Finite-difference velocity of the truth between capture stamps (the truth has no motion state of its own;
// tracked objects publish their tracker's), exponentially smoothed with weight `alpha` on the newest difference.
class VelocityEstimator {
 public:
  explicit VelocityEstimator(double alpha) : alpha_(alpha) {}
  void update(const Pose& pose, Nanos stamp) {
    if (has_last_ && stamp > last_stamp_) {
      const double dt = to_seconds(stamp - last_stamp_);
      const Eigen::Vector3d v = (pose.position - last_.position) / dt;
      const Eigen::Vector3d w = so3_log(pose.orientation * last_.orientation.conjugate()) / dt;
      linear_ = alpha_ * v + (1 - alpha_) * linear_;
      angular_ = alpha_ * w + (1 - alpha_) * angular_;
    }
    last_ = pose;
    last_stamp_ = stamp;
    has_last_ = true;
  }
  const Eigen::Vector3d& linear() const { return linear_; }
  const Eigen::Vector3d& angular() const { return angular_; }

 private:
  double alpha_;
  Pose last_;
  Nanos last_stamp_ = 0;
  bool has_last_ = false;
  Eigen::Vector3d linear_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_ = Eigen::Vector3d::Zero();
};

// What the node keeps of one tracked object beside its track (tracking/track_set.hpp, same index): its model
// for the master, the estimators of its velocities, its statistics, its contact fusion and its learned parameters.
struct NodeTrack {
  ConvexParts model;  // a mesh as the master models it: its hull, or convex parts (empty for a box)
  std::optional<Pose> static_truth_in_sensor;  // an object whose truth the source knows only once (it never moves)
  VelocityEstimator truth_velocity{1.0};
  Histogram error_um, error_udeg;
  Histogram track_ns;  // this object's tracker update, per frame
  // The last few published positions (environment frame) and stamps: the box's speed over a window, for the
  // slave's estimator — a finite difference over 0.2 s, which neither a filter's lag nor one noisy frame moves.
  std::array<Eigen::Vector3d, 7> recent_m{};
  std::array<Nanos, 7> recent_ns{};
  std::size_t recent_count = 0;
  std::uint64_t published = 0;
  bool sliding = false;  // the tracker sees it slide (the latest frame)
  ContactFusion contact;  // the slave's touches correct the published pose along the contact normal
  // Learned parameters (a box of the remote world, with estimation): what was sent, and how often.
  std::optional<PerceptualDeadband> deadband;
  std::uint32_t model_revision = 0;
  std::uint32_t split_revision = 0;  // the first revision that carried the learned split of μ and m (0: none yet)
  std::uint64_t offered_samples = 0;  // the estimate's sample count at the last offer
};

//! The node's writers: the announcement (scene, objects), the poses, the truth (evaluation) and the status.
struct Writers {
  explicit Writers(dds::Participant& p)
      : scene(p.make_writer<mmt::msg::SceneInfo>(dds::topic::kScene, dds::profile::kSceneWriter)),
        objects(p.make_writer<mmt::msg::ObjectDescriptor>(dds::topic::kObjects, dds::profile::kObjectsWriter)),
        poses(p.make_writer<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesWriter)),
        truth(p.make_writer<mmt::msg::ObjectPose>(dds::topic::kGroundTruth, dds::profile::kPosesWriter)),
        status(p.make_writer<mmt::msg::NodeStatus>(dds::topic::kStatus, dds::profile::kStatusWriter)) {}
  std::unique_ptr<dds::Writer<mmt::msg::SceneInfo>> scene;
  std::unique_ptr<dds::Writer<mmt::msg::ObjectDescriptor>> objects;
  std::unique_ptr<dds::Writer<mmt::msg::ObjectPose>> poses;
  std::unique_ptr<dds::Writer<mmt::msg::ObjectPose>> truth;
  std::unique_ptr<dds::Writer<mmt::msg::NodeStatus>> status;
};

// What the run tracks: the environment frame (from the first frame's floor), the set of tracks of the run
// (start-up, loss and re-detection: tracking/track_set.hpp) and what the node keeps beside each track.
struct TrackedScene {
  std::optional<Frame> first;
  Pose sensor_in_env;
  std::optional<TrackSet> set;     // made once the floor is known
  std::vector<NodeTrack> tracks;   // one per track of `set`, same index
  nlohmann::json detection;        // the first object's detection, when it was detected
};

}  // namespace mmt::controlled::node
