#include "domains/controlled/sensing/object_library.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "common/error.hpp"
#include "domains/controlled/sensing/detection.hpp"
#include "tests/unit/controlled/sensing/sensing_support.hpp"

namespace mmt::controlled {
namespace {

namespace fs = std::filesystem;
const fs::path kShipped = fs::path(MMT_SOURCE_DIR) / "domains/controlled/sensing/objects.yaml";

fs::path write_library(const std::string& tag, const std::string& yaml) {
  const fs::path dir = test::make_temp_dir(tag);
  std::ofstream(dir / "objects.yaml") << yaml;
  return dir / "objects.yaml";
}

std::string error_of(const fs::path& file) {
  try {
    ObjectLibrary::load(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ObjectLibrary, ShippedLibraryHasTheBoxAndTheThreeYcbBoxes) {
  const ObjectLibrary lib = ObjectLibrary::load(kShipped);
  const ObjectEntry& box = lib.at("box-21x9x6");
  EXPECT_TRUE(box.dimensions_m.isApprox(Eigen::Vector3d(0.21, 0.09, 0.06)));
  EXPECT_DOUBLE_EQ(box.mass_kg, 0.30);
  for (const char* name : {"ycb-cracker-box", "ycb-sugar-box", "ycb-gelatin-box"}) {
    const ObjectEntry& e = lib.at(name);
    EXPECT_GE(e.dimensions_m.x(), e.dimensions_m.y());
    EXPECT_GE(e.dimensions_m.y(), e.dimensions_m.z());
    EXPECT_GT(e.mass_kg, 0.05);
  }
  EXPECT_THROW(lib.at("no-such-object"), ConfigError);
}

TEST(ObjectLibrary, BadEntriesNameTheEntryAndTheField) {
  const std::string head = "objects:\n  - name: good\n    dimensions: [0.1, 0.1, 0.1]\n    mass: 1\n    friction: 0.5\n"
                           "    restitution: 0.1\n    model: box\n";
  const auto err = [&](const std::string& tag, const std::string& entry) {
    return error_of(write_library(tag, head + entry));
  };
  const std::string base = "  - name: bad\n    dimensions: [0.1, 0.1, 0.1]\n    mass: 1\n    friction: 0.5\n";
  std::string e = err("lib-mass", "  - name: bad\n    dimensions: [0.1, 0.1, 0.1]\n    mass: -2\n    friction: 0.5\n"
                                  "    restitution: 0.1\n    model: box\n");
  EXPECT_NE(e.find("entry 2 ('bad')"), std::string::npos) << e;
  EXPECT_NE(e.find("'mass'"), std::string::npos) << e;
  e = err("lib-restitution", base + "    restitution: 1.5\n    model: box\n");
  EXPECT_NE(e.find("'restitution'"), std::string::npos) << e;
  e = err("lib-dims", "  - name: bad\n    dimensions: [0.1, 0.1]\n    mass: 1\n    friction: 0.5\n"
                      "    restitution: 0.1\n    model: box\n");
  EXPECT_NE(e.find("'dimensions'"), std::string::npos) << e;
  e = err("lib-model", base + "    restitution: 0.1\n    model: {mesh: thing.stl}\n");
  EXPECT_NE(e.find("'model'"), std::string::npos) << e;
  e = err("lib-friction", "  - name: bad\n    dimensions: [0.1, 0.1, 0.1]\n    mass: 1\n    friction: lots\n"
                          "    restitution: 0.1\n    model: box\n");
  EXPECT_NE(e.find("'friction'"), std::string::npos) << e;
  e = err("lib-dup", head.substr(std::string("objects:\n").size()));
  EXPECT_NE(e.find("unique"), std::string::npos) << e;
  EXPECT_NE(error_of(write_library("lib-yaml", "objects: [")).find("object library"), std::string::npos);
}

TEST(ObjectLibrary, RootThatIsNotAMapIsAConfigError) {
  // fuzz_object_library found that a scalar root escaped as YAML::BadSubscript (exit 1 instead of 2).
  EXPECT_NE(error_of(write_library("lib-scalar", "# comment\n c -t")).find("'objects' list"),
            std::string::npos);
  EXPECT_NE(error_of(write_library("lib-seq", "- a\n- b\n")).find("'objects' list"), std::string::npos);
}

TEST(ObjectLibrary, BoxModelCloudLiesOnTheBoxSurface) {
  ObjectEntry e;
  e.dimensions_m = {0.21, 0.09, 0.06};
  const Cloud::Ptr model = sample_model_cloud(e, 0.005);
  ASSERT_GT(model->size(), 1000u);
  const Eigen::Vector3d half = 0.5 * e.dimensions_m;
  for (const auto& p : model->points) {
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>().cwiseAbs();
    EXPECT_TRUE((q.array() <= half.array() + 1e-6).all());
    EXPECT_LT((half - q).minCoeff(), 1e-6) << "on a face";
  }
}

// The YCB entries' edges were measured from these meshes: sampling the mesh into a model cloud must give back
// the library's box (PCA bounding box of the surface) to within a few millimetres.
TEST(ObjectLibrary, YcbMeshesSampleToTheLibraryDimensions) {
  SKIP_WITHOUT_DATA("ycb-box-meshes");
  const ObjectLibrary lib = ObjectLibrary::load(kShipped);
  const std::pair<const char*, const char*> meshes[] = {{"ycb-cracker-box", "003_cracker_box_textured.obj"},
                                                        {"ycb-sugar-box", "004_sugar_box_textured.obj"},
                                                        {"ycb-gelatin-box", "009_gelatin_box_textured.obj"}};
  for (const auto& [name, file] : meshes) {
    ObjectEntry e = lib.at(name);
    e.mesh = test_support::shared_data("ycb-box-meshes") / file;
    const Cloud::Ptr model = sample_model_cloud(e, 0.004);
    const OrientedBox box = fit_oriented_box(*model);
    EXPECT_LT((box.size - e.dimensions_m).cwiseAbs().maxCoeff(), 0.004) << name << ": " << box.size.transpose();
    EXPECT_LT(box.pose.position.norm(), 1e-3) << name << ": the model cloud is centred in its box frame";
  }
}

TEST(ObjectLibrary, MeshEntriesResolveRelativeToTheLibraryAndFailWhenMissing) {
  const fs::path file = write_library("lib-mesh", "objects:\n  - name: m\n    dimensions: [0.1, 0.1, 0.1]\n"
                                                  "    mass: 1\n    friction: 0.5\n    restitution: 0.1\n"
                                                  "    model: {mesh: meshes/m.ply}\n");
  const ObjectLibrary lib = ObjectLibrary::load(file);
  const ObjectEntry& e = lib.at("m");
  EXPECT_EQ(e.mesh, file.parent_path() / "meshes/m.ply");
  try {
    sample_model_cloud(e, 0.005);
    FAIL();
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("object 'm'"), std::string::npos) << err.what();
  }
}

// A library entry whose model is an .obj: the same object as mesh:FILE (geometry, its bounding box, the entry's
// material and symmetry); its dimensions must be the mesh's; a box entry stays a box.
TEST(ObjectLibrary, AnEntryWithAnObjMeshResolvesToThatMeshObject) {
  const fs::path dir = test::make_temp_dir("lib-obj");
  {
    std::ofstream obj(dir / "bracket.obj");
    const TriangleMesh m = bracket_mesh();
    for (const auto& v : m.vertices) obj << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& f : m.faces) obj << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
  }
  const std::string entry = "    mass: 0.2\n    friction: 0.4\n    restitution: 0.1\n    model: {mesh: bracket.obj}\n";
  std::ofstream(dir / "objects.yaml") << "objects:\n  - name: bracket\n    dimensions: [0.14, 0.09, 0.05]\n"
                                      << entry << "  - name: bracket-axial\n    dimensions: [0.14, 0.09, 0.05]\n"
                                      << "    symmetry: axial\n" << entry
                                      << "  - name: bracket-wrong\n    dimensions: [0.14, 0.09, 0.08]\n" << entry
                                      << "  - name: plain\n    dimensions: [0.2, 0.1, 0.05]\n    mass: 0.2\n"
                                      << "    friction: 0.4\n    restitution: 0.1\n    model: box\n";
  const fs::path lib = dir / "objects.yaml";
  const ObjectEntry e = resolve_object("bracket", lib);
  ASSERT_TRUE(e.geometry);
  EXPECT_EQ(e.geometry->faces.size(), bracket_mesh().faces.size());
  EXPECT_LT((e.dimensions_m - Eigen::Vector3d(0.14, 0.09, 0.05)).norm(), 1e-6);  // the mesh's own axes (as written: 6 digits)
  EXPECT_DOUBLE_EQ(e.mass_kg, 0.2);
  EXPECT_TRUE(e.symmetry_auto);
  const ObjectEntry axial = resolve_object("bracket-axial", lib);
  EXPECT_FALSE(axial.symmetry_auto);
  EXPECT_EQ(axial.symmetry, Symmetry::Axial);
  EXPECT_EQ(resolve_object("bracket-axial", lib, "none").symmetry, Symmetry::None);  // --symmetry overrides it
  try {
    resolve_object("bracket-wrong", lib);
    FAIL();
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("'dimensions' say 0.140 x 0.090 x 0.080 m, its mesh 0.140 x 0.090 x 0.050"),
              std::string::npos)
        << err.what();
  }
  EXPECT_FALSE(resolve_object("plain", lib).geometry);
  EXPECT_FALSE(resolve_object("box:0.2x0.1x0.05", lib).geometry);
  EXPECT_TRUE(resolve_object("mesh:" + (dir / "bracket.obj").string(), lib).geometry);
}

TEST(ObjectLibrary, ASymmetryThatIsNotOneOfTheFourIsRefused) {
  const fs::path file = write_library("lib-sym", "objects:\n  - name: m\n    dimensions: [0.1, 0.1, 0.1]\n"
                                                 "    mass: 1\n    friction: 0.5\n    restitution: 0.1\n"
                                                 "    symmetry: spherical\n    model: box\n");
  EXPECT_NE(error_of(file).find("'symmetry' must be auto, none, box or axial"), std::string::npos) << error_of(file);
}

TEST(BoxObject, ParsesAndSortsEdges) {
  const Eigen::Vector3d s = parse_box_object("box:0.06x0.21x0.09");
  EXPECT_DOUBLE_EQ(s.x(), 0.21);
  EXPECT_DOUBLE_EQ(s.y(), 0.09);
  EXPECT_DOUBLE_EQ(s.z(), 0.06);
  EXPECT_THROW(parse_box_object("box:0.2x0.1"), ConfigError);
  EXPECT_THROW(parse_box_object("box:0.2x0.1xabc"), ConfigError);
  EXPECT_THROW(parse_box_object("box:0.2x0.1x-3"), ConfigError);
  EXPECT_THROW(parse_box_object("teapot"), ConfigError);
}

}  // namespace
}  // namespace mmt::controlled
