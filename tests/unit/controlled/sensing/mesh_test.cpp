#include "domains/controlled/sensing/mesh.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.hpp"
#include "tests/unit/controlled/sensing/sensing_support.hpp"

namespace mmt::controlled {
namespace {

namespace fs = std::filesystem;

fs::path temp_obj(const std::string& name, TriangleMesh m, double scale = 1.0) {
  const fs::path p = fs::temp_directory_path() / ("mmt_mesh_test_" + name + ".obj");
  for (auto& v : m.vertices) v *= scale;
  write_obj(m, p.string());
  return p;
}

std::string refusal(const fs::path& p) { return test_support::mesh_refusal(p); }

TEST(Mesh, TheBoxMeshIsClosedOutwardAndMeasured) {
  const TriangleMesh box = box_mesh({0.2, 0.1, 0.05});
  EXPECT_EQ(mesh_fault(box), "");
  EXPECT_NEAR(box.volume(), 0.2 * 0.1 * 0.05, 1e-12);
  EXPECT_NEAR(box.area(), 2 * (0.02 + 0.01 + 0.005), 1e-12);
  const TriangleMesh loaded = load_mesh(temp_obj("box", box));
  EXPECT_EQ(loaded.faces.size(), 12u);
  EXPECT_EQ(loaded.vertices.size(), 8u);
}

TEST(Mesh, TheSharedCanAndBracketLoadWithTheirVolumes) {
  SKIP_WITHOUT_DATA("meshes");
  const TriangleMesh can = load_mesh(test_support::shared_data("meshes/can_330ml.obj"));
  EXPECT_EQ(can.faces.size(), 192u);
  EXPECT_NEAR(can.volume(), 3.923e-4, 2e-6);  // its README's figures
  const TriangleMesh bracket = load_mesh(test_support::shared_data("meshes/l_bracket.obj"));
  EXPECT_NEAR(bracket.volume(), 3.4125e-4, 1e-7);
  EXPECT_NEAR(bracket.bounds().sizes().x(), 0.14, 1e-6);
}

// The YCB meshes repeat a vertex wherever its texture coordinates change: welded, they are closed.
TEST(Mesh, TexturedYcbMeshesAreWeldedClosed) {
  SKIP_WITHOUT_DATA("ycb-box-meshes");
  const TriangleMesh m = load_mesh(test_support::shared_data("ycb-box-meshes/003_cracker_box_textured.obj"));
  EXPECT_GT(m.faces.size(), 10000u);
  EXPECT_GT(m.volume(), 0.0);
}

TEST(Mesh, BadMeshesAreRefusedNamingTheFileAndTheFault) {
  TriangleMesh open = box_mesh({0.2, 0.1, 0.05});
  open.faces.pop_back();
  const fs::path p = temp_obj("open", open);
  EXPECT_NE(refusal(p).find(p.string()), std::string::npos);
  EXPECT_NE(refusal(p).find("not closed"), std::string::npos) << refusal(p);

  EXPECT_NE(refusal(temp_obj("mm", box_mesh({0.2, 0.1, 0.05}), 1000.0)).find("above 1 m"), std::string::npos);
  EXPECT_NE(refusal(temp_obj("tiny", box_mesh({0.005, 0.004, 0.003}))).find("below 1 cm"), std::string::npos);

  TriangleMesh flat = box_mesh({0.2, 0.1, 0.05});
  flat.faces[3] = {flat.faces[3][0], flat.faces[3][0], flat.faces[3][1]};
  EXPECT_NE(refusal(temp_obj("degenerate", flat)).find("degenerate"), std::string::npos);

  EXPECT_NE(refusal(p).find("close its holes"), std::string::npos) << refusal(p);  // and the fix

  EXPECT_NE(refusal("/nonexistent/thing.obj").find("does not exist"), std::string::npos);
  EXPECT_NE(refusal("/tmp/thing.stl").find("use a Wavefront .obj or a .ply"), std::string::npos);
  const fs::path junk = fs::temp_directory_path() / "mmt_mesh_test_junk.obj";
  std::ofstream(junk) << "this is not a mesh\n";
  EXPECT_NE(refusal(junk).find("no faces"), std::string::npos) << refusal(junk);
}

// A mesh whose faces all point inwards (listed clockwise, as a mirrored export writes them) is repaired on load:
// turned outwards, the volume positive, the same faces otherwise; mesh_fault still names it.
TEST(Mesh, AnInsideOutMeshIsTurnedOutwardsOnLoad) {
  TriangleMesh inside_out = box_mesh({0.2, 0.1, 0.05});
  for (auto& f : inside_out.faces) std::swap(f[1], f[2]);
  EXPECT_NE(mesh_fault(inside_out).find("inwards"), std::string::npos);
  const TriangleMesh m = load_mesh(temp_obj("inverted", inside_out));
  EXPECT_NEAR(m.volume(), 0.2 * 0.1 * 0.05, 1e-9);
  EXPECT_EQ(mesh_fault(m), "");
}

TEST(Mesh, SurfaceSamplesLieOnTheSurfaceWithOutwardNormals) {
  const TriangleMesh box = box_mesh({0.2, 0.1, 0.05});
  const SurfaceSamples s = sample_mesh_surface(box, 0.01);
  ASSERT_GT(s.points.size(), 300u);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Eigen::Vector3d q = s.points[i].cwiseAbs();
    const double on_face = std::min({0.1 - q.x(), 0.05 - q.y(), 0.025 - q.z()});
    EXPECT_NEAR(on_face, 0.0, 1e-9);
    EXPECT_GT(s.normals[i].dot(s.points[i]), 0.0);  // outward from the centre
  }
}

// The five-objects scene's own can and bracket: closed, outward, with the shared meshes' volumes.
TEST(Mesh, TheBuiltInCanAndBracketAreClosedWithTheSharedVolumes) {
  const TriangleMesh can = can_mesh(), bracket = bracket_mesh();
  EXPECT_EQ(mesh_fault(can), "");
  EXPECT_EQ(mesh_fault(bracket), "");
  EXPECT_NEAR(can.volume(), 3.923e-4, 2e-6);
  EXPECT_NEAR(bracket.volume(), 3.4125e-4, 1e-9);
  // Hull points: every one a vertex, and all 96 of the can's (each is on its hull).
  const auto hull = hull_points(can, 1024);
  EXPECT_EQ(hull.size(), 96u);
  EXPECT_LE(hull_points(bracket, 1024).size(), 12u);  // the inner corner's two vertices are not on the hull
}

TEST(Mesh, BuiltInMeshesExportAndLoadBackUnchanged) {
  for (const std::string name : {"can", "bracket"}) {
    const TriangleMesh m = builtin_mesh(name);
    const TriangleMesh back = load_mesh(temp_obj("export_" + name, m));
    EXPECT_EQ(back.faces.size(), m.faces.size()) << name;
    // assimp reads in single precision: a micrometre is what survives the round trip
    EXPECT_NEAR(back.volume(), m.volume(), 1e-6 * m.volume()) << name;
    EXPECT_LT((back.bounds().min() - m.bounds().min()).norm(), 1e-6) << name;
    EXPECT_LT((back.bounds().max() - m.bounds().max()).norm(), 1e-6) << name;
  }
  EXPECT_THROW(builtin_mesh("teapot"), ConfigError);
  EXPECT_THROW(write_obj(can_mesh(), "/nonexistent-dir/can.obj"), ConfigError);
}

TEST(Mesh, SymmetryNames) {
  EXPECT_EQ(parse_symmetry("axial"), Symmetry::Axial);
  EXPECT_STREQ(symmetry_name(Symmetry::Box), "box");
  EXPECT_THROW(parse_symmetry("round"), ConfigError);
}

}  // namespace
}  // namespace mmt::controlled
