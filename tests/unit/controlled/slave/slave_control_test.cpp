// The slave's control against a small fake plant (a point-mass tool, or a scripted push), without DDS: what it
// executes, when it holds, how it takes over from another operator, when it learns, and that its tick neither
// allocates nor waits.
#include "domains/controlled/slave/slave_control.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "tests/support/alloc_counter.hpp"
#include "tests/support/expect_error.hpp"
#include "tests/support/wire_samples.hpp"

namespace mmt::controlled {
namespace {

constexpr Nanos kT0 = 1'800'000'000'000'000'000;
constexpr Nanos kMs = 1'000'000;
const WriterId kPrimary{1, 15, 1};
const WriterId kStandby{1, 15, 2};

// A free point-mass tool (semi-implicit Euler at 1 kHz), or — while `pushing` — a tool that slides object
// kObjectId along +x at a steady speed against its Coulomb friction, whatever the actuation.
class FakePlant final : public Plant {
 public:
  static constexpr std::uint32_t kObjectId = 7;
  explicit FakePlant(const Eigen::Vector3d& start, int objects = 1) : objects_(objects) { tool_.position = start; }

  void step(const Eigen::Vector3d& actuation_n) override {
    last_actuation = actuation_n;
    ++steps;
    if (pushing) {
      tool_.velocity = {0.05, 0.0, 0.0};
      tool_.contact_force = {-0.5 * 0.3 * 9.81, 0.0, 0.0};  // μ·m·g of a 0.3 kg box at μ 0.5
      tool_.contact_id = static_cast<int>(kObjectId);
    } else {
      tool_.velocity += actuation_n / kMassKg * kDt;
      tool_.contact_force.setZero();
      tool_.contact_id = -1;
    }
    tool_.position += tool_.velocity * kDt;
  }
  const ToolState& tool() const override { return tool_; }
  int object_count() const override { return objects_; }
  std::uint32_t object_id(int i) const override { return kObjectId + static_cast<std::uint32_t>(i); }

  Eigen::Vector3d last_actuation = Eigen::Vector3d::Zero();
  std::uint64_t steps = 0;
  bool pushing = false;

 private:
  static constexpr double kMassKg = 0.5, kDt = 0.001;
  ToolState tool_;
  int objects_;
};

SlaveConfig config_without_estimation() {
  SlaveConfig c;
  c.estimation = false;
  return c;
}

mmt::msg::OperatorState command_at(std::uint64_t seq, const Eigen::Vector3d& p) {
  mmt::msg::OperatorState s = test::valid_operator(seq, kT0);
  s.device_position(test::vec(p.x(), p.y(), p.z()));
  return s;
}

// Drives the control tick by tick at 1 kHz from kT0; `send` says whether a command goes in before a tick.
struct Rig {
  explicit Rig(const SlaveConfig& config, const Eigen::Vector3d& start = {-0.2, 0.0, 0.12}, int objects = 1)
      : plant(start, objects), control(config, plant, channels) {}

  void run(int ticks, const WriterId& writer, const Eigen::Vector3d* target) {
    for (int i = 0; i < ticks; ++i) {
      if (target) {
        ASSERT_TRUE(channels.commands.push({command_at(++seq, *target), writer}));
      }
      control.tick(now);
      now += kMs;
    }
  }
  std::vector<StateSample> drain_states() {
    std::vector<StateSample> out;
    while (auto s = channels.states.pop()) out.push_back(*s);
    return out;
  }

  FakePlant plant;
  SlaveChannels channels;
  SlaveControl control;
  Nanos now = kT0;
  std::uint64_t seq = 0;
};

TEST(SlaveControl, HoldsStillUntilTheFirstCommandAndHandsOutEveryOtherTick) {
  Rig r(config_without_estimation());
  const Eigen::Vector3d start = r.plant.tool().position;
  r.run(100, kPrimary, nullptr);
  EXPECT_EQ(r.plant.steps, 100u);  // the plant is stepped every tick
  EXPECT_LT((r.plant.tool().position - start).norm(), 1e-9);
  const std::vector<StateSample> states = r.drain_states();
  ASSERT_EQ(states.size(), 50u);  // publish_every 2
  EXPECT_TRUE(states.back().holding);
  EXPECT_EQ(states.back().command_seq, 0u);
  EXPECT_EQ(states.back().stamp_ns, kT0 + 99 * kMs);
  EXPECT_EQ(r.control.stats().hold_ticks, 100u);
  EXPECT_EQ(r.control.stats().holds, 0u);  // never commanded, so never stopped
}

TEST(SlaveControl, FollowsItsOwnersCommandsAndHoldsWhereTheyStopped) {
  Rig r(config_without_estimation());
  const Eigen::Vector3d target{-0.15, 0.02, 0.10};
  r.run(2000, kPrimary, &target);
  EXPECT_LT((r.plant.tool().position - target).norm(), 0.001);  // settled on the command
  EXPECT_EQ(r.channels.owner.load().value_or(WriterId{}), kPrimary);
  std::vector<StateSample> states = r.drain_states();
  ASSERT_FALSE(states.empty());
  EXPECT_FALSE(states.back().holding);
  EXPECT_EQ(states.back().command_seq, r.seq);
  EXPECT_EQ(states.back().following, kPrimary);
  EXPECT_NEAR(states.back().tool[0], r.control.reading().position.x(), 1e-12);
  // The commands stop: after the timeout (0.1 s) the tool holds where it is.
  r.run(300, kPrimary, nullptr);
  EXPECT_EQ(r.control.stats().holds, 1u);
  states = r.drain_states();
  EXPECT_TRUE(states.back().holding);
  EXPECT_LT((r.plant.tool().position - target).norm(), 0.001);
  EXPECT_EQ(r.control.gate().accepted() + r.control.gate().settling(), 2000u);
}

TEST(SlaveControl, TakesOverFromASilentOwnerAtTheHandoverSpeed) {
  SlaveConfig c = config_without_estimation();
  c.handover_speed_m_s = 0.1;
  Rig r(c);
  const Eigen::Vector3d first{-0.2, 0.0, 0.12}, second{0.0, 0.0, 0.12};  // 0.2 m apart
  r.run(500, kPrimary, &first);
  r.run(150, kPrimary, nullptr);  // the owner falls silent: hold
  double fastest_reference = 0.0, fastest_tool = 0.0;
  for (int i = 0; i < 4000; ++i) {
    r.run(1, kStandby, &second);
    if (r.control.controller().lag_m() > 0.0005)  // catching up (the cap is lifted within half a millimetre)
      fastest_reference = std::max(fastest_reference, r.control.controller().reference_velocity().norm());
    fastest_tool = std::max(fastest_tool, r.plant.tool().velocity.norm());
  }
  EXPECT_EQ(r.control.gate().handovers(), 1u);
  EXPECT_EQ(r.control.gate().owner(), kStandby);
  EXPECT_LT((r.plant.tool().position - second).norm(), 0.001);  // caught up
  EXPECT_LE(fastest_reference, 0.1 + 1e-9);  // the reference no faster than the cap
  EXPECT_LT(fastest_tool, 0.15);              // and the tool behind it (the spring overshoots a ramp a little)
  EXPECT_GT(r.control.stats().max_handover_gap_s, 0.1);  // held at least the command timeout
  EXPECT_LT(r.control.stats().max_handover_gap_s, 0.2);
}

TEST(SlaveControl, LearnsOnlyWhileTheTrackerSeesTheObjectMove) {
  SlaveConfig c;
  c.priors = {FrictionMassConfig{}};
  Rig r(c);
  r.plant.pushing = true;
  r.run(500, kPrimary, nullptr);  // pushing, but the tracker saw nothing move
  EXPECT_FALSE(r.control.estimate(0).has_value());
  EXPECT_EQ(r.channels.estimation.size(), 0u);
  for (int i = 0; i < 500; ++i) {
    r.control.observe_motion(0, r.now);
    r.run(1, kPrimary, nullptr);
  }
  ASSERT_TRUE(r.control.estimate(0).has_value());
  EXPECT_GT(r.control.estimate(0)->parameters.samples, 0u);
  const std::optional<EstimationSample> row = r.channels.estimation.pop();
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(row->object_id, FakePlant::kObjectId);
  EXPECT_NEAR(row->push_n, 0.5 * 0.3 * 9.81, 0.2);
  EXPECT_FALSE(r.control.estimate(1).has_value());  // no such object
  EXPECT_FALSE(r.control.estimate(-1).has_value());
}

TEST(SlaveControl, NeverAllocatesAndDropsWhatAFullChannelCannotTake) {
  SlaveConfig c;
  c.priors = {FrictionMassConfig{}};
  Rig r(c);
  const Eigen::Vector3d target{-0.15, 0.0, 0.10};
  r.run(100, kPrimary, &target);  // warm-up
  r.plant.pushing = true;
  test::AllocationCounter allocations;
  for (int i = 0; i < 3000; ++i) {  // nobody drains the states (1024 slots at 500 Hz) nor the estimation
    r.control.observe_motion(0, r.now);
    r.run(1, kPrimary, &target);
  }
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(r.channels.states.size(), 1024u);
  EXPECT_GT(r.channels.states_dropped.load(), 0u);
  EXPECT_EQ(r.control.stats().ticks, 3100u);
}

TEST(SlaveControl, RefusesAPlantItCannotLearnAbout) {
  SlaveConfig c;
  c.priors = {FrictionMassConfig{}};
  test::expect_config_error([&] { Rig r(c, {-0.2, 0.0, 0.12}, 2); }, "one prior per box");
  test::expect_config_error([&] { Rig r(config_without_estimation(), {-0.2, 0.0, 0.12}, Plant::kMaxObjects + 1); },
                            "at most 8 objects");
  SlaveConfig bad = config_without_estimation();
  bad.command_timeout_s = 0.0;
  test::expect_config_error([&] { Rig r(bad); }, "--slave-command-timeout");
}

}  // namespace
}  // namespace mmt::controlled
