// The slave over DDS in one process, on a fake plant: commands come in on mmt/operator through its I/O thread,
// its states go out on mmt/slave and into slave.csv, one row per published state.
#include "domains/controlled/slave/slave.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "common/dds/names.hpp"
#include "common/time.hpp"
#include "tests/support/unit_domains.hpp"
#include "tests/support/wire_samples.hpp"

namespace mmt::controlled {
namespace {

constexpr int kTestDomain = test::unit_domain::kSlave;
const std::string kRepoQos = std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml";

// A point-mass tool at 1 kHz (the plant's step is the slave's only clock-free work).
class PointMassPlant final : public Plant {
 public:
  PointMassPlant() { tool_.position = {-0.2, 0.0, 0.12}; }
  void step(const Eigen::Vector3d& actuation_n) override {
    tool_.velocity += actuation_n / 0.5 * 0.001;
    tool_.position += tool_.velocity * 0.001;
  }
  const ToolState& tool() const override { return tool_; }
  int object_count() const override { return 0; }
  std::uint32_t object_id(int) const override { return 0; }

 private:
  ToolState tool_;
};

std::size_t lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(Slave, ExecutesCommandsFromDdsAndPublishesWhatTheToolDoes) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("mmt_slave_test_" + std::to_string(::getpid())))
                              .string();
  SlaveConfig config;
  config.estimation = false;
  config.log_dir = dir;
  PointMassPlant plant;
  dds::Participant controlled(kRepoQos, kTestDomain), master(kRepoQos, kTestDomain);
  auto commands = master.make_writer<mmt::msg::OperatorState>(dds::topic::kOperator, dds::profile::kOperatorWriter);
  auto states = master.make_reader<mmt::msg::SlaveState>(dds::topic::kSlave, dds::profile::kSlaveReader);
  std::uint64_t published = 0;
  {
    Slave slave(config, plant, controlled);
    std::atomic<bool> stop{false};
    std::thread t([&] { slave.run(stop); });
    const Eigen::Vector3d target{-0.15, 0.02, 0.10};
    mmt::msg::SlaveState last;
    std::uint64_t received = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
    for (std::uint64_t seq = 1; std::chrono::steady_clock::now() < end; ++seq) {
      mmt::msg::OperatorState s = test::valid_operator(seq, wall_now_ns());
      s.device_position(test::vec(target.x(), target.y(), target.z()));
      commands->write(s);
      while (states->take(last)) ++received;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    stop = true;
    t.join();
    EXPECT_EQ(slave.error(), "");
    EXPECT_GT(received, 200u);  // about 500 Hz once matched
    EXPECT_FALSE(last.holding());
    EXPECT_EQ(last.following_writer(), commands->id());
    EXPECT_LT((slave.tool_position() - target).norm(), 0.002);
    const nlohmann::json j = slave.summary();
    EXPECT_GT(j["commands_accepted"].get<int>(), 500);
    EXPECT_EQ(j["handoff_dropped"].get<int>(), 0);
    published = j["states_published"].get<std::uint64_t>();
    EXPECT_EQ(published, j["ticks"].get<std::uint64_t>() / 2);  // every state the control handed out went out
  }
  EXPECT_EQ(lines(dir + "/slave.csv"), published + 1);  // the header, then one row per published state
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mmt::controlled
