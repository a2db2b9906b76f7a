// The set of tracks of a run: start-up detection, loss and re-detection as mmt-controlled and mmt-track-eval run
// them, on the hidden scenario (a panel hides the moving object from frame 60 to 90) with every frame tracked.
#include <gtest/gtest.h>

#include <optional>

#include "domains/controlled/sensing/mesh.hpp"
#include "domains/controlled/sensing/preprocess.hpp"
#include "domains/controlled/sim/synthetic_source.hpp"
#include "domains/controlled/tracking/track_set.hpp"

namespace mmt::controlled {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::uint64_t kHiddenFrom = 60, kShownAgain = 90;  // 2 s and 3 s at 30 Hz

ObjectEntry mesh_entry(const std::string& name, TriangleMesh mesh, Symmetry symmetry) {
  ObjectEntry e;
  e.name = name;
  e.geometry = std::make_shared<const TriangleMesh>(std::move(mesh));
  e.dimensions_m = e.geometry->bounds().sizes();  // in the mesh's own axes: the can's are not longest first
  e.symmetry = symmetry;
  return e;
}

// What one track went through: its loss windows, and its error on the first frame after it was found again.
struct Seen {
  std::vector<LossMonitor::Window> windows;
  std::optional<double> found_error_mm, found_error_deg;
  double max_error_mm = 0;  // over every frame it was tracked (not lost)
};

// The node's loop without DDS: the floor from the first frame, each object detected in it (the first as the
// scene's moving one, the others among the rest), then per frame the preprocessing and every track's step. The
// truth scores only: the first object's from the frame, the still ones' from the source.
std::vector<Seen> run(const SyntheticConfig& sc, const std::vector<ObjectEntry>& objects, int frames) {
  SyntheticSource source(sc);
  const Intrinsics in = source.intrinsics();
  Preprocessor pre(PreprocessConfig{0.01, Roi{}, FloorRemovalConfig{}});
  std::optional<Frame> frame = source.next();
  EXPECT_TRUE(pre.learn(*frame->cloud));
  TrackSetConfig tc;
  tc.tracker.threads = 1;
  TrackSet tracks(tc, pre.floor().floor(), pre.floor().cut_height_m());
  for (const ObjectEntry& e : objects) tracks.detect_start(e, *frame->cloud, in);
  const std::vector<FurtherObject> still = source.further_objects();
  std::vector<Seen> seen(objects.size());
  Cloud points;
  StageTimes stages;
  for (int i = 0; i < frames && frame; ++i, frame = source.next()) {
    pre.process(*frame->cloud, points, stages);
    const Nanos stamp = static_cast<Nanos>(static_cast<double>(frame->seq) / in.fps * 1e9);
    for (std::size_t k = 0; k < tracks.size(); ++k) {
      const bool was_lost = tracks.tracks()[k].loss.lost();
      const TrackStep step = tracks.step(k, points, frame->cloud.get(), in, stamp, frame->seq);
      if (step.lost) continue;
      const Pose truth = k == 0 ? *frame->truth_in_sensor : *still.at(k - 1).truth_in_sensor;
      const double mm = translation_distance(step.result.pose_in_sensor, truth) * 1e3;
      seen[k].max_error_mm = std::max(seen[k].max_error_mm, mm);
      if (!was_lost || seen[k].found_error_mm) continue;
      seen[k].found_error_mm = mm;
      seen[k].found_error_deg =
          symmetric_rotation_angle(step.result.pose_in_sensor, truth, tracks.tracks()[k].symmetry()) / kDeg;
    }
  }
  for (std::size_t k = 0; k < tracks.size(); ++k) seen[k].windows = tracks.tracks()[k].loss.windows();
  return seen;
}

// The hidden scenario with `mesh` (null: the box) as the moving object, tracked over 4 s.
Seen hidden(const std::optional<ObjectEntry>& mesh) {
  SyntheticConfig sc;
  sc.scenario = Scenario::Hidden;
  ObjectEntry box;
  box.name = "box";
  box.dimensions_m = sc.box_size_m;
  if (mesh) {
    sc.object_mesh = mesh->geometry;
    sc.box_size_m = mesh->dimensions_m;
  }
  return run(sc, {mesh ? *mesh : box}, 120).front();
}

// Lost behind the panel, found again within 10 frames of being visible again, and placed there by its own fit:
// within 2 mm and 2° (what its symmetry hides left out) of the truth on the first frame after re-detection.
void expect_found_again(const Seen& s, const std::string& what) {
  ASSERT_EQ(s.windows.size(), 1u) << what;
  EXPECT_GE(s.windows[0].from_frame, kHiddenFrom) << what;
  EXPECT_LE(s.windows[0].from_frame, kHiddenFrom + 8) << what;
  EXPECT_GE(s.windows[0].to_frame, kShownAgain) << what;
  EXPECT_LE(s.windows[0].to_frame, kShownAgain + 10) << what << " never found again (0) or late";
  ASSERT_TRUE(s.found_error_mm.has_value()) << what;
  EXPECT_LT(*s.found_error_mm, 2.0) << what;
  EXPECT_LT(*s.found_error_deg, 2.0) << what;
}

TEST(TrackSet, AHiddenBoxIsLostAndFoundAgain) { expect_found_again(hidden(std::nullopt), "box"); }

// The can's edges are not longest first in its own axes (66 x 66 x 115 mm): re-detection sorts them as the box
// detection reports a cluster's, and restarts the tracker at the mesh's fit, whose axis stands up — the
// cluster's box has its x (the longest edge) along the can's axis, 90° off.
TEST(TrackSet, AHiddenCanIsFoundAgainByItsMeshFit) {
  expect_found_again(hidden(mesh_entry("can", can_mesh(), Symmetry::Axial)), "can");
}

TEST(TrackSet, AHiddenBracketIsFoundAgainByItsMeshFit) {
  expect_found_again(hidden(mesh_entry("bracket", bracket_mesh(), Symmetry::None)), "bracket");
}

// Five objects, the moving box hidden (a lower panel: the four still ones behind it stay in view): the box is
// lost and found again; the others are never lost and stay within 3 mm.
TEST(TrackSet, OneOfFiveObjectsIsHiddenAndFoundAgainWhileTheOthersKeepTracking) {
  SyntheticConfig sc;
  sc.scenario = Scenario::Hidden;
  sc.panel_size_m.z() = 0.40;
  const auto& k = SyntheticConfig::kStillSlots;
  const std::vector<ObjectEntry> still = {
      [] {
        ObjectEntry e;
        e.name = "flat box";
        e.dimensions_m = {0.18, 0.12, 0.04};
        return e;
      }(),
      [] {
        ObjectEntry e;
        e.name = "small box";
        e.dimensions_m = {0.10, 0.07, 0.04};
        return e;
      }(),
      mesh_entry("can", can_mesh(), Symmetry::Axial), mesh_entry("bracket", bracket_mesh(), Symmetry::None)};
  for (std::size_t i = 0; i < still.size(); ++i)
    sc.still_objects.push_back({still[i].dimensions_m, still[i].geometry, k[i][0], k[i][1], k[i][2], still[i].name,
                                still[i].symmetry});
  ObjectEntry box;
  box.name = "box";
  box.dimensions_m = sc.box_size_m;
  std::vector<ObjectEntry> objects{box};
  objects.insert(objects.end(), still.begin(), still.end());
  const std::vector<Seen> seen = run(sc, objects, 120);
  expect_found_again(seen[0], "box");
  for (std::size_t i = 1; i < seen.size(); ++i) {
    EXPECT_TRUE(seen[i].windows.empty()) << objects[i].name << " lost at " << seen[i].windows[0].from_frame;
    EXPECT_LT(seen[i].max_error_mm, 3.0) << objects[i].name;
  }
}

// The one detection places a mesh by its fit, whatever order its edges are given in.
TEST(TrackSet, DetectionPlacesAMeshByItsFitWithItsEdgesInAnyOrder) {
  SyntheticConfig sc;
  const ObjectEntry can = mesh_entry("can", can_mesh(), Symmetry::Axial);
  sc.object_mesh = can.geometry;
  sc.box_size_m = can.dimensions_m;
  SyntheticSource source(sc);
  const Frame frame = *source.next();
  Preprocessor pre(PreprocessConfig{0.01, Roi{}, FloorRemovalConfig{}});
  ASSERT_TRUE(pre.learn(*frame.cloud));
  const DetectionScene scene{pre.floor().floor(), pre.floor().cut_height_m(), frame.cloud.get(), &source.intrinsics()};
  const auto shape = MeshShape::build(*can.geometry);
  for (const Eigen::Vector3d& edges : {can.dimensions_m, Eigen::Vector3d(0.115, 0.066, 0.066)}) {
    const std::optional<ObjectDetection> d = detect_object(*frame.cloud, scene, DetectionConfig{}, edges, shape);
    ASSERT_TRUE(d.has_value());
    EXPECT_TRUE(d->detection.size_matches) << edges.transpose();
    EXPECT_LT(translation_distance(d->pose, *frame.truth_in_sensor) * 1e3, 2.0);
    EXPECT_LT(symmetric_rotation_angle(d->pose, *frame.truth_in_sensor, Symmetry::Axial) / kDeg, 2.0);
    // The cluster's box is no pose for the can: its x, the longest edge, is the can's axis.
    EXPECT_GT(symmetric_rotation_angle(d->detection.box.pose, *frame.truth_in_sensor, Symmetry::Axial) / kDeg, 45.0);
  }
}

}  // namespace
}  // namespace mmt::controlled
