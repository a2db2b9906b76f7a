// Mesh objects end to end: rendered by ray casting in the synthetic scene, found by detection, tracked with the
// distance-field likelihood, scored over their symmetry.
#include <gtest/gtest.h>

#include "domains/controlled/eval/track_eval.hpp"
#include "domains/controlled/sim/synthetic_source.hpp"
#include "tests/unit/controlled/sensing/sensing_support.hpp"

namespace mmt::controlled {
namespace {

// From detection on one thread: `mesh` rendered and tracked as itself, or (null) the box primitive of `size` in
// the same frame — the same pose as the mesh, whose bounding box it is.
EvalRun track(const std::shared_ptr<const TriangleMesh>& mesh, const Eigen::Vector3d& size, Symmetry symmetry,
              Scenario scenario, int frames) {
  SyntheticConfig sc;
  sc.scenario = scenario;
  sc.object_mesh = mesh;
  sc.box_size_m = size;
  SyntheticSource source(sc);
  EvalConfig c;
  if (mesh) c.tracker.mesh = MeshShape::build(*mesh);
  c.tracker.box_size_m = size;
  c.tracker.symmetry = symmetry;
  if (mesh) c.tracker.symmetry_frame = c.tracker.mesh->symmetry_frame;
  c.tracker.threads = 1;
  c.init_detect = true;
  c.frames = frames;
  return run_eval(source, c);
}

EvalRun track_mesh(const std::string& file, Symmetry symmetry, Scenario scenario, int frames = 150) {
  const auto mesh = std::make_shared<TriangleMesh>(load_mesh(test_support::shared_data(file)));
  return track(mesh, mesh->bounds().sizes(), symmetry, scenario, frames);
}

// What a shape hides is found from the shape: a can's spin, a box's half-turns, nothing of an L bracket.
TEST(MeshTracking, SymmetryIsFoundFromTheShape) {
  EXPECT_EQ(MeshShape::build(can_mesh())->symmetry, Symmetry::Axial);
  EXPECT_EQ(MeshShape::build(box_mesh({0.2, 0.1, 0.05}))->symmetry, Symmetry::Box);
  EXPECT_EQ(MeshShape::build(bracket_mesh())->symmetry, Symmetry::None);
}

// `mesh` with its vertices moved by `move`: the same object, its origin 23, 8 and 15 mm from its centre and its
// axes turned in its frame (as the YCB meshes are).
// `tilt` false: turned about z only (6 deg), so it still rests on a face in the scene, which stands its frame
// upright.
TriangleMesh off_centre(TriangleMesh mesh, Pose* move_out = nullptr, bool tilt = true) {
  Pose move;
  move.position = {0.023, 0.008, 0.015};
  move.orientation = tilt ? Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized())
                          : Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ());
  for (auto& v : mesh.vertices) v = move * v;
  if (move_out) *move_out = move;
  return mesh;
}

// The angle between two axes as lines, rad.
double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

// A box's half-turns and a can's spin are about the mesh's centre and principal axes, wherever its origin is.
TEST(MeshTracking, SymmetryIsFoundAboutTheCentreWhateverTheMeshFrame) {
  Pose move;
  const auto box = MeshShape::build(off_centre(box_mesh({0.17, 0.1, 0.045}), &move));
  ASSERT_EQ(box->symmetry, Symmetry::Box);
  EXPECT_LT((box->symmetry_frame.position - move.position).norm(), 1e-4);
  for (int k = 0; k < 3; ++k) {  // each of its axes is one of the box's
    const Eigen::Vector3d axis = box->symmetry_frame.orientation * Eigen::Vector3d::Unit(k);
    double best = M_PI;
    for (int j = 0; j < 3; ++j) best = std::min(best, line_angle(axis, move.orientation * Eigen::Vector3d::Unit(j)));
    EXPECT_LT(best, 1e-3) << "axis " << k;
  }
  const auto can = MeshShape::build(off_centre(can_mesh()));
  ASSERT_EQ(can->symmetry, Symmetry::Axial);
  EXPECT_LT((can->symmetry_frame.position - move.position).norm(), 1e-4);
  EXPECT_LT(line_angle(can->symmetry_frame.orientation * Eigen::Vector3d::UnitZ(),
                       move.orientation * Eigen::Vector3d::UnitZ()), 1e-3);
  EXPECT_EQ(MeshShape::build(off_centre(bracket_mesh()))->symmetry, Symmetry::None);
}

// A box-shaped mesh whose origin is off its centre and whose axes are turned in its frame is found, tracked and
// scored as the centred one: its pose is its own frame's, its errors up to its half-turns about its centre (the
// sugar box's mesh was 38 mm off, 0 % success, when the fit settled on the other of two equivalent poses).
TEST(MeshTracking, AMeshAwayFromItsOriginTracksAndEvaluatesAsTheCentredOne) {
  const auto centred = std::make_shared<TriangleMesh>(box_mesh({0.17, 0.1, 0.045}));
  const auto moved = std::make_shared<TriangleMesh>(off_centre(*centred, nullptr, false));
  const EvalRun a = track(centred, centred->bounds().sizes(), Symmetry::Box, Scenario::Translate, 120);
  const EvalRun b = track(moved, moved->bounds().sizes(), Symmetry::Box, Scenario::Translate, 120);
  EXPECT_DOUBLE_EQ(b.metrics.success_rate, 1.0);
  EXPECT_LT(b.metrics.trans_mean_mm, 1.5);
  EXPECT_LT(b.metrics.rot_mean_deg, 1.0);
  EXPECT_LT(b.metrics.trans_mean_mm, 1.3 * a.metrics.trans_mean_mm + 0.3) << "centred " << a.metrics.trans_mean_mm;
  EXPECT_LT(b.detection_error_mm, 5.0);
}

// The YCB sugar box's scan looks the same half a turn about its long axis: found a box about its centre, and
// tracked within 1.5 mm / 1 deg up to that.
TEST(MeshTracking, TheSugarBoxMeshIsABoxAboutItsOwnCentre) {
  SKIP_WITHOUT_DATA("ycb-box-meshes");
  const auto mesh =
      std::make_shared<TriangleMesh>(load_mesh(test_support::shared_data("ycb-box-meshes/004_sugar_box_textured.obj")));
  const auto shape = MeshShape::build(*mesh);
  EXPECT_EQ(shape->symmetry, Symmetry::Box);
  EXPECT_GT((shape->symmetry_frame.position - Eigen::Vector3d::Zero()).norm(), 0.01);  // its origin is off-centre
  const EvalRun r = track(mesh, mesh->bounds().sizes(), shape->symmetry, Scenario::Translate, 120);
  EXPECT_DOUBLE_EQ(r.metrics.success_rate, 1.0);
  EXPECT_LT(r.metrics.trans_mean_mm, 1.5);
  EXPECT_LT(r.metrics.rot_mean_deg, 1.0);
}

TEST(MeshTracking, TheCanIsFoundAndTrackedWithItsAxisAsALine) {
  SKIP_WITHOUT_DATA("meshes");
  const EvalRun r = track_mesh("meshes/can_330ml.obj", Symmetry::Axial, Scenario::Combined);
  EXPECT_DOUBLE_EQ(r.metrics.success_rate, 1.0);
  EXPECT_LT(r.metrics.trans_mean_mm, 1.5);
  EXPECT_LT(r.metrics.rot_mean_deg, 1.5);
  EXPECT_LT(r.detection_error_mm, 5.0);
}

TEST(MeshTracking, TheNonConvexBracketIsFoundAndTracked) {
  SKIP_WITHOUT_DATA("meshes");
  const EvalRun r = track_mesh("meshes/l_bracket.obj", Symmetry::None, Scenario::Translate);
  EXPECT_DOUBLE_EQ(r.metrics.success_rate, 1.0);
  EXPECT_LT(r.metrics.trans_mean_mm, 1.5);
  EXPECT_LT(r.metrics.rot_mean_deg, 1.5);
  EXPECT_LT(r.detection_error_deg, 3.0);
}

// The YCB cracker box as its scanned mesh and as the box primitive of its bounding box in the same pose: within
// 20 % of each other.
TEST(MeshTracking, AYcbBoxMeshTracksAsWellAsTheSameBoxAsAPrimitive) {
  SKIP_WITHOUT_DATA("ycb-box-meshes");
  const std::string file = "ycb-box-meshes/003_cracker_box_textured.obj";
  const EvalRun mesh = track_mesh(file, Symmetry::None, Scenario::Translate, 120);
  const Eigen::Vector3d size = load_mesh(test_support::shared_data(file)).bounds().sizes();
  const EvalRun box = track(nullptr, size, Symmetry::Box, Scenario::Translate, 120);
  EXPECT_DOUBLE_EQ(mesh.metrics.success_rate, 1.0);
  EXPECT_LT(mesh.metrics.trans_mean_mm, 1.2 * box.metrics.trans_mean_mm + 0.2) << "box " << box.metrics.trans_mean_mm;
}

}  // namespace
}  // namespace mmt::controlled
