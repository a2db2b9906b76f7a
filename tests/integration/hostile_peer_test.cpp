// A hostile or broken peer on the domain (a participant of ours writing what another DDS implementation could):
// malformed object descriptors (restitution 5, 0.5 mm edges, the floor's id, NaN poses, a hull without points)
// and a flood of invalid poses for the real object. The master must keep its 1 kHz loop, reject and count every
// one, and keep modelling the real box from the real stream.
#include <gtest/gtest.h>

#include <atomic>
#include <limits>
#include <thread>

#include "common/dds/names.hpp"
#include "common/dds/participant.hpp"
#include "common/time.hpp"
#include "tests/support/host_margins.hpp"
#include "tests/support/process.hpp"
#include "tests/support/wait_for.hpp"
#include "tests/support/wire_samples.hpp"

namespace mmt::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<mmt::msg::ObjectDescriptor> malformed_objects() {
  std::vector<mmt::msg::ObjectDescriptor> out;
  auto d = valid_box(1);  // the real object's id, announced first with a bad value
  d.restitution(5.0);
  out.push_back(d);
  d = valid_box(7);
  d.box_size(vec(0.0005, 0.0005, 0.0005));
  out.push_back(d);
  out.push_back(valid_box(0));
  d = valid_box(8);
  auto t = d.initial_pose();
  t.position().z(kNaN);
  d.initial_pose(t);
  out.push_back(d);
  d = valid_box(9);
  d.shape(mmt::msg::SHAPE_CONVEX_HULL);
  out.push_back(d);
  return out;
}

TEST(HostilePeer, MasterKeepsItsLoopAndModelsTheRealBox) {
  const std::string dir = make_temp_dir("hostile");
  const std::string domain = "131";
  Process master({MMT_MASTER_BIN, "--duration", "11", "--domain", domain, "--rt-priority", "0", "--evaluate",
                  "--summary-json", dir + "/master.json"});
  dds::Participant peer(std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml", std::stoi(domain));
  auto objects = peer.make_writer<mmt::msg::ObjectDescriptor>(dds::topic::kObjects, dds::profile::kObjectsWriter);
  auto poses = peer.make_writer<mmt::msg::ObjectPose>(dds::topic::kPoses, dds::profile::kPosesWriter);
  // Sequenced on discovery: the master's readers matched ours before the hostile samples go out.
  ASSERT_TRUE(wait_for([&] { return objects->matched() > 0 && poses->matched() > 0; }, std::chrono::seconds(20)));
  for (const auto& d : malformed_objects()) objects->write(d);
  ASSERT_TRUE(master.wait_for_output("rejected", 10)) << master.output_so_far();  // they arrived

  std::atomic<bool> stop{false};
  std::thread flood([&] {  // 500 Hz of invalid poses for the real object, frame numbers far ahead of the real ones
    for (std::uint64_t k = 0; !stop; ++k) {
      auto p = valid_pose(1, 1'000'000 + k, wall_now_ns());
      if (k % 3 == 0) p.quality(7.0f);
      if (k % 3 == 1) p.linear_velocity(vec(kNaN, 0, 0));
      if (k % 3 == 2) p.pose(pose_at(-0.125, 0.0, 1e9));
      poses->write(p);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  const auto c = run_process({MMT_CONTROLLED_BIN, "--duration", "7", "--scenario", "translate", "--domain", domain,
                              "--summary-json", dir + "/controlled.json"},
                             60);
  stop = true;
  flood.join();
  const auto m = master.wait(30);
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const auto mj = read_json(dir + "/master.json");
  ASSERT_TRUE(mj.is_object()) << m.output;
  EXPECT_EQ(mj["objects"].get<int>(), 1);  // the real box, after its malformed twin was refused
  EXPECT_GE(mj["objects_rejected"].get<int>(), 5);
  EXPECT_GT(mj["poses_rejected"].get<int>(), 1000);
  EXPECT_GT(mj["corrections_applied"].get<int>(), 150);  // the real stream kept coming through
  EXPECT_NEAR(mj["haptic"]["rate_hz"].get<double>(), 1000.0, kHapticRateToleranceHz);
  ASSERT_TRUE(mj.contains("model_error_mm"));
  EXPECT_LT(mj["model_error_mm"]["max"].get<double>(), 20.0);
  EXPECT_EQ(mj["init"], "detection");
}

}  // namespace
}  // namespace mmt::test
