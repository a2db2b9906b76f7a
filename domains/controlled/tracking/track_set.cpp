#include "domains/controlled/tracking/track_set.hpp"

#include <algorithm>
#include <cstdio>
#include <functional>

#include "common/time.hpp"
#include "common/error.hpp"
#include "common/log.hpp"

namespace mmt::controlled {
namespace {
// An object's edges as detection reports a box's: longest first (a mesh's bounding box is in its own axes).
Eigen::Vector3d sorted_edges(Eigen::Vector3d edges_m) {
  std::sort(edges_m.data(), edges_m.data() + 3, std::greater<>());
  return edges_m;
}
}  // namespace

std::optional<ObjectDetection> detect_object(const Cloud& points, const DetectionScene& scene, DetectionConfig config,
                                             const Eigen::Vector3d& edges_m,
                                             const std::shared_ptr<const MeshShape>& mesh) {
  config.expected_size = sorted_edges(edges_m);
  std::optional<Detection> det = detect_box(points, scene.floor, scene.floor_cut_m, config);
  if (!det) return std::nullopt;
  ObjectDetection found{std::move(*det), {}};
  found.pose = found.detection.box.pose;
  // The cluster's box says where; the mesh's own fit says how it is turned (only for a cluster of its size: a
  // caller that takes another places it itself).
  if (mesh && found.detection.size_matches)
    found.pose = place_mesh(mesh, found.detection.box, scene.floor, *found.detection.points, scene.organized,
                            scene.intrinsics)
                     .pose;
  return found;
}

TrackSet::TrackSet(TrackSetConfig config, const Plane& floor, double floor_cut_m)
    : config_(std::move(config)), floor_(floor), floor_cut_m_(floor_cut_m) {
  // A shape the caller built already (mmt-track-eval builds it once for all its runs) is the mesh's.
  if (config_.tracker.mesh && config_.tracker.mesh->mesh)
    shapes_.emplace_back(config_.tracker.mesh->mesh.get(), config_.tracker.mesh);
}

std::shared_ptr<const MeshShape> TrackSet::shape_of(const std::shared_ptr<const TriangleMesh>& mesh) {
  for (const auto& [m, shape] : shapes_)
    if (m == mesh.get()) return shape;
  return shapes_.emplace_back(mesh.get(), MeshShape::build(*mesh)).second;
}

Track& TrackSet::add(const ObjectEntry& entry, const Pose& start_in_sensor, const char* init) {
  const std::size_t index = tracks_.size();
  Track& t = tracks_.emplace_back();
  t.id = config_.first_id + static_cast<std::uint32_t>(index);
  t.entry = entry;
  t.box = entry.geometry ? object_box(*entry.geometry) : PrincipalBox{Pose{}, entry.dimensions_m};
  TrackerSettings settings = config_.tracker;
  settings.box_size_m = entry.dimensions_m;
  settings.mesh = nullptr;
  if (t.entry.geometry) {
    t.shape = shape_of(t.entry.geometry);
    settings.mesh = t.shape;
    if (t.entry.symmetry_auto) {  // what its shape hides, and where
      t.entry.symmetry = t.shape->symmetry;
      t.entry.symmetry_frame = t.shape->symmetry_frame;
    }
    settings.symmetry = t.entry.symmetry;
    settings.symmetry_frame = t.entry.symmetry_frame;
  }
  settings.seed = config_.tracker.seed + index;
  settings.floor = floor_;  // its fit leaves out the band above the floor cut
  t.tracker = make_tracker(settings);
  t.start_in_sensor = start_in_sensor;
  t.init = init;
  t.tracker->reset(start_in_sensor);
  t.held_in_sensor = start_in_sensor;
  regions_.push_back({start_in_sensor.inverse(), t.entry.dimensions_m});
  return t;
}

namespace {
std::string edges_text(const Eigen::Vector3d& dimensions) {
  const Eigen::Vector3d e = sorted_edges(dimensions);
  char text[80];
  std::snprintf(text, sizeof text, "%.3f x %.3f x %.3f m", e.x(), e.y(), e.z());
  return text;
}
}  // namespace

ObjectDetection TrackSet::detect_start(const ObjectEntry& entry, const Cloud& frame, const Intrinsics& intrinsics) {
  const bool first = tracks_.empty();
  Cloud rest;  // a further object: among the points not inside an object placed before it
  if (!first) points_outside_others(frame, regions_, regions_.size(), config_.other_object_margin_m, rest);
  const std::shared_ptr<const MeshShape> shape = entry.geometry ? shape_of(entry.geometry) : nullptr;
  const DetectionScene scene{floor_, floor_cut_m_, &frame, &intrinsics};
  std::optional<ObjectDetection> found =
      detect_object(first ? frame : rest, scene, config_.detection, entry.dimensions_m, shape);
  if (!found)
    throw RuntimeError("detection found no object above the floor in the first frame (" + entry.name + ")");
  const Detection& det = found->detection;
  log::info("detected %s: %s", entry.name.c_str(), det.describe().c_str());
  if (!det.size_matches && !first)
    throw RuntimeError("detection found no box like '" + entry.name + "' (" + edges_text(entry.dimensions_m) +
                       ") beside the objects before it in the first frame; " + det.closest() +
                       ". Give its size (--object box:LxWxH or a library entry) or move it apart from the others");
  if (!det.size_matches && !config_.detection.accept_size_mismatch)
    throw RuntimeError(det.mismatch(entry.name, sorted_edges(entry.dimensions_m)));
  if (!det.size_matches) {
    log::warn("--accept-size-mismatch: tracking a cluster %.1f mm off '%s' (tolerance %.1f mm)",
              det.size_error_m * 1e3, entry.name.c_str(), config_.detection.size_tolerance_m * 1e3);
    if (shape) found->pose = place_mesh(shape, det.box, floor_, *det.points, &frame, &intrinsics).pose;
  }
  add(entry, found->pose, "detection");
  return std::move(*found);
}

bool TrackSet::redetect(Track& t, const Cloud& points, const Cloud* organized, const Intrinsics& intrinsics,
                        std::uint64_t seq) {
  DetectionConfig dc = config_.detection;
  dc.skip_unlike_clusters = true;  // tried every frame while lost: an occluder in view must stay cheap
  const std::optional<ObjectDetection> found =
      detect_object(points, {floor_, floor_cut_m_, organized, &intrinsics}, dc, t.entry.dimensions_m, t.shape);
  if (!found || !found->detection.size_matches) return false;
  t.tracker->reset(found->pose);
  t.held_in_sensor = found->pose;
  t.loss.found(seq);
  log::info("object %u found again at frame %llu: %s", t.id, static_cast<unsigned long long>(seq),
            found->detection.describe().c_str());
  return true;
}

TrackStep TrackSet::step(std::size_t k, const Cloud& all, const Cloud* organized, const Intrinsics& intrinsics,
                         Nanos capture_ns, std::uint64_t seq, bool touched) {
  Track& t = tracks_[k];
  TrackStep s;
  s.points = &all;
  if (tracks_.size() > 1) {
    points_outside_others(all, regions_, k, config_.other_object_margin_m, t.input);
    s.points = &t.input;
  }
  if (t.loss.lost()) redetect(t, *s.points, organized, intrinsics, seq);
  if (t.loss.lost()) {
    s.result.pose_in_sensor = t.held_in_sensor;  // said, not hidden: the last good pose, quality 0
    s.result.quality = t.loss.update(0.0, 0, seq);
  } else {
    const Nanos u0 = mono_now_ns();
    s.result = t.tracker->update(TrackerInput{*s.points, organized, &intrinsics, capture_ns, touched});
    s.update_ns = mono_now_ns() - u0;
    s.updated = true;
    s.result.quality = t.loss.update(s.result.quality, s.points->size(), seq);
    if (t.loss.lost()) {
      s.result.pose_in_sensor = t.held_in_sensor;
      log::warn("object %u lost at frame %llu: too little of it is seen; holding its last pose, re-detecting", t.id,
                static_cast<unsigned long long>(seq));
    } else {
      t.held_in_sensor = s.result.pose_in_sensor;
    }
  }
  s.lost = t.loss.lost();
  t.velocity = s.lost ? Eigen::Vector3d::Zero() : s.result.velocity;
  regions_[k].sensor_in_object = s.result.pose_in_sensor.inverse();
  return s;
}

PixelWindow TrackSet::window(const Intrinsics& intrinsics, double dt_s, double margin_m) const {
  PixelWindow w;
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    const Track& t = tracks_[k];
    if (t.loss.lost()) return PixelWindow{};
    const Eigen::Vector3d h = 0.5 * t.entry.dimensions_m;
    const Eigen::AlignedBox3d bounds = t.shape ? t.shape->mesh->bounds() : Eigen::AlignedBox3d(-h, h);
    const PixelWindow o = object_window(intrinsics, t.held_in_sensor, bounds, t.velocity, dt_s, margin_m);
    if (o.empty()) return PixelWindow{};
    w = k == 0 ? o : window_union(w, o);
  }
  return w;
}

}  // namespace mmt::controlled
