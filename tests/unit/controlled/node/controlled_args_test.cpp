// mmt-controlled's command line: what the node is asked to track.
#include "domains/controlled/node/controlled_node.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.hpp"
#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {
namespace {

TEST(ControlledArgs, ObjectListNamesEveryTrackedObject) {
  const char* two[] = {"mmt-controlled", "--object", "box:0.21x0.09x0.06,box:0.05x0.12x0.08"};
  const auto c = parse_controlled_args(3, two);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->object_entry.name, "box:0.21x0.09x0.06");
  ASSERT_EQ(c->more_objects.size(), 1u);
  EXPECT_EQ(c->more_objects[0].dimensions_m, Eigen::Vector3d(0.12, 0.08, 0.05));  // sorted, longest first
  const char* one[] = {"mmt-controlled"};
  EXPECT_TRUE(parse_controlled_args(1, one)->more_objects.empty());
  const char* empty[] = {"mmt-controlled", "--object", "box:0.21x0.09x0.06,"};
  EXPECT_THROW(parse_controlled_args(3, empty), ConfigError);
  const char* unknown[] = {"mmt-controlled", "--object", "box:0.21x0.09x0.06,no-such-object"};
  EXPECT_THROW(parse_controlled_args(3, unknown), ConfigError);
}

// The remote world of --scenario teleop simulates boxes: a mesh object there would be rendered as its box and
// tracked against its mesh, so it is refused at start, naming the object and the fix.
TEST(ControlledArgs, TeleopWithAMeshObjectIsRefused) {
  const std::filesystem::path obj = std::filesystem::temp_directory_path() / "mmt_args_test_box.obj";
  {
    std::ofstream f(obj);
    const TriangleMesh m = box_mesh({0.2, 0.1, 0.05});
    for (const auto& v : m.vertices) f << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& t : m.faces) f << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  const std::string spec = "mesh:" + obj.string();
  const char* teleop[] = {"mmt-controlled", "--scenario", "teleop", "--object", spec.c_str()};
  try {
    parse_controlled_args(5, teleop);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("simulates boxes, not 'mmt_args_test_box'"), std::string::npos) << e.what();
  }
  const char* tracked[] = {"mmt-controlled", "--scenario", "translate", "--object", spec.c_str()};
  EXPECT_TRUE(parse_controlled_args(5, tracked).has_value());  // elsewhere a mesh is fine
}

}  // namespace
}  // namespace mmt::controlled
