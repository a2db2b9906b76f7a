#pragma once
// The controlled domain (mmt-controlled): depth source → preprocessing → tracking → environment frame → DDS.
// Two threads (thesis §4.4): acquisition + preprocessing at the source rate, tracking on the latest frame (a frame
// the tracker is too slow for is dropped and counted). Publishes mmt/scene and mmt/objects once (reliable,
// transient-local), then an ObjectPose per tracked frame and the truth on mmt/ground_truth when the source knows it.
#include "domains/controlled/sensing/library_box.hpp"
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/view/scene_view.hpp"
#include "domains/controlled/tracking/tracker_factory.hpp"
#include "domains/controlled/sensing/detection.hpp"
#include "domains/controlled/sensing/object_library.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sensing/source.hpp"
#include "domains/controlled/sim/synthetic_scene.hpp"
#include "domains/controlled/sim/synthetic_source.hpp"
#include "domains/controlled/sim/remote_world.hpp"
#include "domains/controlled/estimation/deadband.hpp"
#include "domains/controlled/slave/slave.hpp"

namespace mmt::controlled {

//! Where the first pose comes from: detection (§3.4, the default), or the source's truth (evaluation only).
enum class InitMode { Detect, Truth };

struct ControlledConfig {
  CommonOptions common;
  std::string source = "synthetic";
  std::string object = "box:0.21x0.09x0.06";   //!< what to track
  Eigen::Vector3d box_size_m = library_box_size_m();  //!< parsed from `object`
  std::uint64_t frames = 0;                      //!< stop after N frames (0 = no limit)
  ObjectEntry object_entry;                      //!< the library entry (or the box:LxWxH stand-in) tracked
  std::vector<ObjectEntry> more_objects;         //!< `--object A,B,...`: further objects, detected in frame 1
  std::string objects_file;                      //!< object library; empty = domains/controlled/sensing/objects.yaml
  bool fast = false;                             //!< recorded sources: no 30 Hz pacing, no dropped frames
  std::string record_dir;                        //!< --record: write every acquired frame here (pcd:DIR layout)
  InitMode init = InitMode::Detect;
  DetectionConfig detection;
  Roi roi;                                       //!< preprocessing crop, sensor frame
  std::optional<Eigen::Vector3d> env_origin_in_sensor;  //!< environment origin (projected on the floor)
  SyntheticConfig synthetic;
  FloorRemovalConfig floor;
  TrackerSettings tracker;
  //! Preprocess each frame only in the tracked objects' image window, grown by this, m (0: the whole frame); the
  //! whole frame anyway before the first tracked frame and while an object is lost.
  double window_margin_m = 0.05;
  double status_period_s = 1.0;
  bool slave = false;                            //!< --slave sim: execute mmt/operator on the remote world
  double world_friction = -1.0;                  //!< --world-friction: box–floor μ of the remote world (< 0: the library's)
  double world_mass_scale = 1.0;                 //!< --world-mass-scale: remote mass = library mass × this
  SlaveConfig slave_config;                      //!< its `estimation`: --no-estimation turns it off
  DeadbandConfig deadband;                       //!< --estimation-deadband
  double tool_radius_m = 0.005;                  //!< the slave tool's sphere: the master's proxy radius
  view::ViewOptions view;                        //!< --view, --screenshot
};

//! The source named by config.source; a synthetic source renders `live` each frame when given (teleop).
std::unique_ptr<FrameSource> make_source(const ControlledConfig& config, SyntheticSource::LiveWorld live = {});
//! Parses argv into a validated config; nothing when --help was asked (the help text is printed).
std::optional<ControlledConfig> parse_controlled_args(int argc, const char* const* argv);


//! Runs until the duration/frame limit or a stop signal; returns the summary (see README "Summary JSON").
nlohmann::json run_controlled(const ControlledConfig& config);

}  // namespace mmt::controlled
