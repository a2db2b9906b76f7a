#include "domains/controlled/sensing/mesh_file.hpp"

#include <gtest/gtest.h>

#include "tests/unit/controlled/sensing/sensing_support.hpp"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/error.hpp"
#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {
namespace {

namespace fs = std::filesystem;

const fs::path kSeeds = fs::path(MMT_SOURCE_DIR) / "tests/fuzz/corpus/mesh_file";

std::string refusal(const fs::path& p) { return test_support::mesh_refusal(p); }

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path write(const std::string& name, const std::string& bytes) {
  const fs::path p = fs::temp_directory_path() / ("mmt_mesh_file_test_" + name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

const char* const kHeader =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
const char* const kTetrahedronBody = "0 0 0\n0.1 0 0\n0 0.1 0\n0 0 0.1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

// The files that hung assimp 5.2 (a PLY cut before end_header: it spun ignoring SIGINT) and aborted it (faces
// naming vertices the file lacks: an ai_assert in its triangulation) are refused, at once, naming file and fault.
TEST(MeshFile, TheFilesThatHungAndAbortedAssimpAreRefusedAtOnce) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path cut = kSeeds / "cut-before-end-header-spun-assimp.ply";
  EXPECT_NE(refusal(cut).find(cut.string()), std::string::npos);
  EXPECT_NE(refusal(cut).find("ends before 'end_header'"), std::string::npos) << refusal(cut);
  const fs::path few = kSeeds / "fewer-vertices-than-faces-aborted-assimp.ply";
  EXPECT_NE(refusal(few).find("names vertex 4, but the file has 4 vertices"), std::string::npos) << refusal(few);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(MeshFile, TheSeedBoxesLoadInEachEncoding) {
  for (const char* name : {"box.ply", "box-binary.ply", "box.obj"}) {
    const TriangleMesh m = load_mesh(kSeeds / name);
    EXPECT_EQ(m.faces.size(), 12u) << name;
    EXPECT_NEAR(m.volume(), 0.2 * 0.1 * 0.06, 1e-9) << name;
  }
}

TEST(MeshFile, ABinaryPlyCutShortIsRefused) {
  const std::string bytes = read(kSeeds / "box-binary.ply");
  EXPECT_EQ(ply_fault(bytes), "");
  EXPECT_NE(ply_fault(bytes.substr(0, bytes.size() - 5)).find("the file ends within face 11"), std::string::npos)
      << ply_fault(bytes.substr(0, bytes.size() - 5));
  std::string big = bytes;  // the same box announced big-endian: its indices are then out of range
  big.replace(big.find("binary_little_endian"), std::strlen("binary_little_endian"), "binary_big_endian");
  EXPECT_NE(ply_fault(big), "");
}

TEST(MeshFile, PlyFaultsAreNamed) {
  const std::string ok = std::string(kHeader) + kTetrahedronBody;
  EXPECT_EQ(ply_fault(ok), "");
  const auto fault = [&](const std::string& from, const std::string& to) {
    std::string s = ok;
    s.replace(s.find(from), from.size(), to);
    return ply_fault(s);
  };
  EXPECT_NE(fault("0.1 0 0\n", "nan 0 0\n").find("vertex 1: its x is not a finite number"), std::string::npos);
  EXPECT_NE(fault("0.1 0 0\n", "0.1 zero 0\n").find("vertex 1: 'zero' is not a number"), std::string::npos);
  EXPECT_NE(fault("3 0 2 1\n", "2 0 2\n").find("face 0 has 2 corners"), std::string::npos);
  EXPECT_NE(fault("3 0 2 1\n", "3 0 -2 1\n").find("face 0 names vertex -2"), std::string::npos);
  EXPECT_NE(fault("3 0 2 1\n", "3 0 2 1 7\n").find("face 0 has more values"), std::string::npos);
  EXPECT_NE(fault("3 1 2 3\n", "").find("the file ends before face 3"), std::string::npos);
  EXPECT_NE(fault("property float y", "property quad y").find("unknown type"), std::string::npos);
  EXPECT_NE(fault("property float z", "property float w").find("no scalar property 'z'"), std::string::npos);
  EXPECT_NE(fault("element face 4", "element face 0").find("it has no faces"), std::string::npos);
  EXPECT_NE(fault("vertex_indices", "corners").find("no list property vertex_indices"), std::string::npos);
  EXPECT_NE(fault("format ascii 1.0", "format text 1.0").find("header line 2"), std::string::npos);
  EXPECT_NE(fault("ply\n", "PLY\n").find("begin with the line 'ply'"), std::string::npos);
  EXPECT_NE(ply_fault("").find("end_header"), std::string::npos);
}

TEST(MeshFile, ObjFaultsAreNamed) {
  const std::string ok = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nvn 0 0 1\nf 1 3 2\nf 1//1 2//1 4//1\nf -4 -1 -2\nf 2 3 4\n";
  EXPECT_EQ(obj_fault(ok), "");
  const auto fault = [&](const std::string& from, const std::string& to) {
    std::string s = ok;
    s.replace(s.find(from), from.size(), to);
    return obj_fault(s);
  };
  EXPECT_NE(fault("f 2 3 4", "f 2 3 5").find("line 9 names vertex 5, but the file has 4"), std::string::npos);
  EXPECT_NE(fault("f 1 3 2", "f -5 3 2").find("line 6: '-5' counts back past the first vertex"), std::string::npos);
  EXPECT_NE(fault("1//1 2//1", "1//2 2//1").find("names normal 2, but the file has 1"), std::string::npos);
  EXPECT_NE(fault("1//1 2//1", "1/1 2/1").find("names texture coordinate 1, but the file has 0"), std::string::npos);
  EXPECT_NE(fault("f 2 3 4", "f 2 3").find("a face needs 3"), std::string::npos);
  EXPECT_NE(fault("f 2 3 4", "f 2 x 4").find("'x' is no corner"), std::string::npos);
  EXPECT_NE(fault("v 0.1 0 0", "v inf 0 0").find("line 2: 'inf' is not a finite number"), std::string::npos);
  EXPECT_NE(fault("v 0.1 0 0", "v 0.1 0").find("line 2: a vertex needs x, y and z"), std::string::npos);
  EXPECT_NE(obj_fault("v 0 0 0\n# f 1 1 1\n").find("no faces"), std::string::npos);
}

TEST(MeshFile, ADirectoryIsRefusedAsNoFile) {
  const fs::path dir = fs::temp_directory_path() / "mmt_mesh_file_test_dir.obj";
  fs::create_directories(dir);
  EXPECT_NE(refusal(dir).find("is not a file"), std::string::npos) << refusal(dir);
}

TEST(MeshFile, CheckMeshFileNamesTheFile) {
  const fs::path p = write("cut.ply", std::string(kHeader).substr(0, 40));
  try {
    check_mesh_file(p);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "mesh " + p.string() + " is refused: its header ends before 'end_header' (is the "
                                     "file cut short?)");
  }
}

}  // namespace
}  // namespace mmt::controlled
