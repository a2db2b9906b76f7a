#pragma once
// The controlled domain (mmt-controlled): depth source → preprocessing → tracking → environment frame → DDS.
// Two threads (thesis §4.4): acquisition + preprocessing at the source rate, tracking on the latest frame (a frame
// the tracker is too slow for is dropped and counted). Publishes mmt/scene and mmt/objects once (reliable,
// transient-local), then an ObjectPose per tracked frame and the truth on mmt/ground_truth when the source knows it.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/cli.hpp"
#include "domains/controlled/pcl_tracker.hpp"
#include "domains/controlled/preprocess.hpp"
#include "domains/controlled/source.hpp"
#include "domains/controlled/synthetic_scene.hpp"

namespace mmt::controlled {

struct ControlledConfig {
  CommonOptions common;
  std::string source = "synthetic";
  std::string object = "box:0.21x0.09x0.06";   //!< what to track
  Eigen::Vector3d box_size_m{0.21, 0.09, 0.06};  //!< parsed from `object`
  std::uint64_t frames = 0;                      //!< stop after N frames (0 = no limit)
  SyntheticConfig synthetic;
  FloorRemovalConfig floor;
  PclKldConfig tracker;
  double status_period_s = 1.0;
};

//! The source named by config.source.
std::unique_ptr<FrameSource> make_source(const ControlledConfig& config);
//! The tracker selected by the config.
std::unique_ptr<Tracker> make_tracker(const ControlledConfig& config);

//! Parses argv into a validated config; nothing when --help was asked (the help text is printed).
std::optional<ControlledConfig> parse_controlled_args(int argc, const char* const* argv);

//! "box:LxWxH" in metres → full edges sorted longest first (x) to shortest (z); ConfigError naming the fix.
Eigen::Vector3d parse_box_object(const std::string& spec);

//! Runs until the duration/frame limit or a stop signal; returns the summary (see README "Summary JSON").
nlohmann::json run_controlled(const ControlledConfig& config);

}  // namespace mmt::controlled
