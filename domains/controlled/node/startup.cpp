// The controlled node's start-up: the first frame's floor, each object's first pose (detection or, with --init
// truth, the source's truth), the node's side of every track, and the announcement of the scene and its objects.
#include "domains/controlled/node/startup.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "common/error.hpp"
#include "common/log.hpp"
#include "domains/controlled/node/wire.hpp"

namespace mmt::controlled::node {
namespace {

std::string format_box(const Eigen::Vector3d& s) {
  std::ostringstream o;
  o << "box:" << s.x() << "x" << s.y() << "x" << s.z();
  return o.str();
}

nlohmann::json detection_json(const ObjectDetection& found, Symmetry symmetry, const Pose& frame,
                              const std::optional<Pose>& truth) {
  const Detection& det = found.detection;
  nlohmann::json j = {{"size_m", {det.box.size.x(), det.box.size.y(), det.box.size.z()}},
                      {"size_error_mm", det.size_error_m * 1e3},
                      {"size_matches", det.size_matches},
                      {"clusters", det.candidates}};
  if (truth) {  // evaluation only: how far detection (a mesh: its fit) was from the truth
    const Pose same = closest_symmetric(found.pose, *truth, symmetry, frame);  // up to what looks the same
    j["position_error_mm"] = translation_distance(same, *truth) * 1e3;
    j["rotation_error_deg"] = rotation_angle(same, *truth) * 180.0 / M_PI;
  }
  return j;
}

}  // namespace

TrackedScene initial_poses(const ControlledConfig& c, FrameSource& source, Preprocessor& pre) {
  TrackedScene st;
  st.first = source.next();
  if (!st.first) throw RuntimeError("the source " + source.description() + " delivered no frame");
  const Frame& first = *st.first;
  if (!pre.learn(*first.cloud)) {
    // A crop that cut the floor away is the user's input: name it and its fix.
    if (c.roi.min.array().isFinite().any() || c.roi.max.array().isFinite().any())
      throw ConfigError("--roi: no floor plane found in the first frame inside the crop; the floor must be inside "
                        "it: widen --roi (ZMAX beyond the floor's distance, sensor frame) or leave it out");
    throw RuntimeError("no floor plane found in the first frame; the floor must be visible");
  }
  const FloorRemoval& floor = pre.floor();
  st.sensor_in_env = sensor_in_environment(floor.floor(), c.env_origin_in_sensor);
  if (c.init == InitMode::Truth && !first.truth_in_sensor)
    throw ConfigError("--init truth: the source " + source.description() + " gives no truth; use --init detect");
  const std::vector<FurtherObject> further = source.further_objects();
  TrackSet& set = st.set.emplace(TrackSetConfig{c.tracker, c.detection, kOtherObjectMarginM, kObjectId},
                                 floor.floor(), floor.cut_height_m());
  const Intrinsics& in = source.intrinsics();
  // The node's side of the track just added: a mesh as the master models it, and a still object's known truth.
  const auto added = [&](const std::optional<Pose>& static_truth) {
    NodeTrack& n = st.tracks.emplace_back();
    const Track& t = set.tracks().back();
    if (t.entry.geometry) n.model = convex_parts(*t.entry.geometry, kMaxHullPoints, kMaxParts);
    n.static_truth_in_sensor = static_truth;
  };
  if (c.init == InitMode::Truth) {
    set.add(c.object_entry, *first.truth_in_sensor, "truth");
  } else {
    const ObjectDetection found = set.detect_start(c.object_entry, *first.cloud, in);
    st.detection = detection_json(found, set.tracks().back().symmetry(), set.tracks().back().symmetry_frame(),
                                  first.truth_in_sensor);
  }
  added(std::nullopt);
  for (std::size_t k = 0; k < c.more_objects.size(); ++k) {
    set.detect_start(c.more_objects[k], *first.cloud, in);
    // five-objects renders the listed objects as its still ones, in order: their truth is known.
    const bool known = c.synthetic.scenario == Scenario::FiveObjects && k < further.size();
    added(known ? further[k].truth_in_sensor : std::nullopt);
  }
  // Objects the source knows of beside the first (two-objects' second box), unless --object listed them.
  for (const FurtherObject& f : c.more_objects.empty() ? further : std::vector<FurtherObject>{}) {
    ObjectEntry box = c.object_entry;  // the first object's material
    box.dimensions_m = f.size_m;
    box.name = f.name.empty() ? format_box(box.dimensions_m) : f.name;
    box.geometry = f.mesh;
    box.symmetry = f.symmetry;
    box.mesh.clear();
    if (c.init == InitMode::Truth && f.truth_in_sensor)
      set.add(box, *f.truth_in_sensor, "truth");
    else
      set.detect_start(box, *first.cloud, in);
    added(f.truth_in_sensor);
  }
  return st;
}

void announce(const FrameSource& source, const Preprocessor& pre, const TrackedScene& st, Writers& out) {
  out.scene->write(scene_info(source, pre.floor().floor(), st.sensor_in_env));
  for (std::size_t k = 0; k < st.tracks.size(); ++k)
    out.objects->write(descriptor(st.set->tracks()[k], st.tracks[k], st.sensor_in_env));
}

void log_start(const Preprocessor& pre, const TrackedScene& st) {
  std::string names;
  for (const Track& t : st.set->tracks()) names += (names.empty() ? "" : ", ") + t.entry.name;
  const FloorRemoval& floor = pre.floor();
  log::info("floor normal (sensor) = [%.3f %.3f %.3f], cut at %.1f mm; tracking %s with %s (first pose from %s)",
            floor.floor().normal.x(), floor.floor().normal.y(), floor.floor().normal.z(),
            floor.cut_height_m() * 1e3, names.c_str(), st.set->tracks().front().tracker->name().c_str(),
            st.set->tracks().front().init);
}

}  // namespace mmt::controlled::node
