// mmt-controlled's command line: what the node is asked to track.
#include "domains/controlled/node/controlled_node.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

// The remote world of --scenario teleop holds what the tracker tracks: a mesh object is accepted there (it is
// simulated as its hull or convex parts); more than five objects are refused, naming the count.
TEST(ControlledArgs, TeleopTakesMeshObjectsAndAtMostFive) {
  const std::filesystem::path obj = std::filesystem::temp_directory_path() / "mmt_args_test_box.obj";
  {
    std::ofstream f(obj);
    const TriangleMesh m = box_mesh({0.2, 0.1, 0.05});
    for (const auto& v : m.vertices) f << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& t : m.faces) f << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  const std::string spec = "mesh:" + obj.string();
  const char* teleop[] = {"mmt-controlled", "--scenario", "teleop", "--object", spec.c_str()};
  const auto c = parse_controlled_args(5, teleop);
  ASSERT_TRUE(c.has_value());
  EXPECT_TRUE(c->object_entry.geometry != nullptr);
  const std::string six = spec + "," + spec + "," + spec + "," + spec + "," + spec + "," + spec;
  const char* many[] = {"mmt-controlled", "--scenario", "teleop", "--object", six.c_str()};
  try {
    parse_controlled_args(5, many);
    FAIL() << "accepted six objects";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 5 objects in --object (6 given)"), std::string::npos) << e.what();
  }
}

// --scenario teleop-clutter is teleop with its own four objects: the library box first, a smaller box, the can and
// the L bracket (built-in meshes); an --object list beside it is refused.
TEST(ControlledArgs, TeleopClutterNamesItsFourObjects) {
  const char* clutter[] = {"mmt-controlled", "--scenario", "teleop-clutter"};
  const auto c = parse_controlled_args(3, clutter);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->synthetic.scenario, Scenario::Teleop);
  EXPECT_TRUE(c->slave);
  ASSERT_EQ(c->more_objects.size(), 3u);
  EXPECT_EQ(c->object_entry.geometry, nullptr);
  EXPECT_EQ(c->more_objects[0].geometry, nullptr);
  EXPECT_EQ(c->more_objects[1].name, "can");
  EXPECT_NE(c->more_objects[1].geometry, nullptr);
  EXPECT_EQ(c->more_objects[2].name, "bracket");
  const char* both[] = {"mmt-controlled", "--scenario", "teleop-clutter", "--object", "box:0.2x0.1x0.05"};
  EXPECT_THROW(parse_controlled_args(5, both), ConfigError);
}

std::string refusal(std::vector<const char*> args) {
  args.insert(args.begin(), "mmt-controlled");
  try {
    parse_controlled_args(static_cast<int>(args.size()), args.data());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// Options that would have no effect are refused, naming the option and what it needs, so that nobody believes a
// parameter took effect; with what they need they are accepted.
TEST(ControlledArgs, OptionsThatDoNotApplyAreRefusedNamingWhatTheyNeed) {
  const std::string dir = std::filesystem::temp_directory_path() / "mmt_args_test_rec";
  std::filesystem::create_directories(dir);
  const std::string pcd = "pcd:" + dir;
  EXPECT_NE(refusal({"--scenario", "teleop", "--source", pcd.c_str()}).find("--scenario applies only with --source synthetic"),
            std::string::npos);
  for (const char* o : {"--world-friction", "--world-mass-scale"})
    EXPECT_NE(refusal({o, "0.8"}).find(std::string(o) + " applies only with --scenario teleop"), std::string::npos) << o;
  EXPECT_NE(refusal({"--no-estimation"}).find("--no-estimation applies only with the simulated slave"), std::string::npos);
  EXPECT_NE(refusal({"--slave-max-force", "5"}).find("--slave-max-force applies only with"), std::string::npos);
  EXPECT_NE(refusal({"--scenario", "teleop", "--no-estimation", "--estimation-deadband", "0.2"})
                .find("--estimation-deadband applies only with the slave's estimation"),
            std::string::npos);
  EXPECT_NE(refusal({"--symmetry", "axial"}).find("--symmetry applies only with a mesh object"), std::string::npos);
  EXPECT_NE(refusal({"--fast"}).find("--fast applies only with --source pcd:DIR"), std::string::npos);
  EXPECT_EQ(refusal({"--scenario", "teleop", "--world-friction", "0.8", "--world-mass-scale", "2", "--no-estimation"}),
            "");
}

TEST(ControlledArgs, MisleadingInputsGetMessagesThatSayWhatIsWrong) {
  EXPECT_NE(refusal({"--particles", "2000.5"}).find("--particles: '2000.5' is not an integer"), std::string::npos);
  EXPECT_NE(refusal({"--object", "box:0.21,0.09,0.06"}).find("separate a box's edges by 'x', not ','"),
            std::string::npos);
  EXPECT_NE(refusal({"--object", "box:0.21,0.09,0.06"}).find("box:0.21x0.09x0.06"), std::string::npos);
  const std::string dir = std::filesystem::temp_directory_path();
  EXPECT_NE(refusal({"--objects", dir.c_str()}).find("is a directory"), std::string::npos)
      << refusal({"--objects", dir.c_str()});
  EXPECT_NE(refusal({"--interface", "192.0.2.1"}).find("not an address of this host"), std::string::npos);
  // Issue 41's probe: the range the help gives, a placement that is not @side, a --log folder that cannot be made.
  EXPECT_NE(refusal({"--scenario", "teleop", "--slave-apparent-mass", "5"})
                .find("--slave-apparent-mass: 5 is out of range [0, 0.5]"), std::string::npos);
  EXPECT_NE(refusal({"--object", "mesh:can.obj@top"}).find("unknown placement '@top'"), std::string::npos)
      << refusal({"--object", "mesh:can.obj@top"});
  EXPECT_NE(refusal({"--log", "/proc/forbidden"}).find("--log '/proc/forbidden'"), std::string::npos);
  EXPECT_NE(refusal({"--scenario", "teleop", "--scenario", "static"}).find("--scenario is given twice"),
            std::string::npos);
}

}  // namespace
}  // namespace mmt::controlled
