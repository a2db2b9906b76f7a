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
