// SimOperatorDevice: reproducible scripted operator, Falcon-like read/write, and the full press → hold → slide →
// lift cycle closed through a GodObjectProxy on a PhysicsWorld.
#include "domains/master/devices/sim_device.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/error.hpp"
#include "domains/master/model/haptic_proxy.hpp"
#include "domains/master/model/physics_world.hpp"
#include "tests/support/alloc_counter.hpp"

namespace mmt::master {
namespace {

// A 1-D wall under the hand (device frame): F = k·penetration along +z.
Eigen::Vector3d wall_force(const DeviceState& s, double wall_z) {
  return Eigen::Vector3d(0, 0, s.position.z() < wall_z ? 500.0 * (wall_z - s.position.z()) : 0.0);
}

struct Sample {
  Eigen::Vector3d position;
  SimPhase phase;
};

std::vector<Sample> run_against_wall(const SimOperatorConfig& cfg, int ticks) {
  SimOperatorDevice dev(cfg);
  dev.show_target(Eigen::Vector3d(0.0, 0.0, -0.03));
  std::vector<Sample> out;
  DeviceState s;
  for (int i = 0; i < ticks; ++i) {
    EXPECT_TRUE(dev.read(s));
    out.push_back({s.position, dev.phase()});
    EXPECT_TRUE(dev.write(wall_force(s, -0.03)));
  }
  return out;
}

TEST(SimOperatorDevice, SameSeedSameTrajectory) {
  SimOperatorConfig cfg;
  cfg.seed = 42;
  const auto a = run_against_wall(cfg, 8000);
  const auto b = run_against_wall(cfg, 8000);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].position, b[i].position) << i;  // bit for bit
    ASSERT_EQ(a[i].phase, b[i].phase) << i;
  }
}

TEST(SimOperatorDevice, DifferentSeedsDiffer) {
  SimOperatorConfig c1;
  c1.seed = 1;
  SimOperatorConfig c2;
  c2.seed = 2;
  const auto a = run_against_wall(c1, 8000);
  const auto b = run_against_wall(c2, 8000);
  double max_diff = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) max_diff = std::max(max_diff, (a[i].position - b[i].position).norm());
  EXPECT_GT(max_diff, 5e-4);  // different per-cycle offsets and speeds, not just sensor noise
}

TEST(SimOperatorDevice, ReadNoiseDoesNotChangeTheScript) {
  SimOperatorConfig cfg;
  SimOperatorDevice reads_every_tick(cfg);
  SimOperatorDevice never_reads(cfg);
  DeviceState s;
  for (int i = 0; i < 3000; ++i) {
    reads_every_tick.read(s);
    reads_every_tick.write(Eigen::Vector3d::Zero());
    never_reads.write(Eigen::Vector3d::Zero());
    ASSERT_EQ(reads_every_tick.set_point(), never_reads.set_point()) << i;
    ASSERT_EQ(reads_every_tick.hand_position(), never_reads.hand_position()) << i;
  }
}

TEST(SimOperatorDevice, SaturatesCommandedForce) {
  SimOperatorDevice dev;
  ASSERT_TRUE(dev.write(Eigen::Vector3d(20.0, 0.0, 0.0)));
  EXPECT_NEAR(dev.applied_force().norm(), dev.spec().max_force_n, 1e-12);
  EXPECT_GT(dev.applied_force().x(), 0.0);
  EXPECT_EQ(dev.saturation_count(), 1u);
  ASSERT_TRUE(dev.write(Eigen::Vector3d(0.0, 3.0, -1.0)));
  EXPECT_EQ(dev.applied_force(), Eigen::Vector3d(0.0, 3.0, -1.0));
  EXPECT_EQ(dev.saturation_count(), 1u);
  EXPECT_FALSE(dev.write(Eigen::Vector3d(std::nan(""), 0.0, 0.0)));  // refused
  EXPECT_EQ(dev.applied_force(), Eigen::Vector3d::Zero());
}

TEST(SimOperatorDevice, ReadIsQuantisedClampedAndDoesNotAdvance) {
  SimOperatorConfig cfg;
  cfg.position_noise_m = 0.0;
  SimOperatorDevice dev(cfg);
  dev.show_target(Eigen::Vector3d(0.0, 0.0, dev.spec().workspace_min.z()));  // the script heads down to it
  const double q = dev.spec().position_resolution_m;
  DeviceState a;
  DeviceState b;
  for (int i = 0; i < 500; ++i) {
    dev.write(Eigen::Vector3d::Zero());
    ASSERT_TRUE(dev.read(a));
    ASSERT_TRUE(dev.read(b));
    ASSERT_EQ(a.position, b.position);  // reading does not advance time
    for (int k = 0; k < 3; ++k) {
      const double steps = a.position[k] / q;
      ASSERT_NEAR(steps, std::round(steps), 1e-6) << "axis " << k;
    }
    ASSERT_LE((a.position - dev.hand_position()).cwiseAbs().maxCoeff(), 0.5 * q + 1e-12);
  }
  EXPECT_EQ(dev.ticks(), 500u);
  // Shove the hand far below the workspace: the reading stops at the workspace bottom.
  for (int i = 0; i < 300; ++i) dev.write(Eigen::Vector3d(0, 0, -8.0));
  ASSERT_LT(dev.hand_position().z(), dev.spec().workspace_min.z());
  ASSERT_TRUE(dev.read(a));
  EXPECT_EQ(a.position.z(), dev.spec().workspace_min.z());
}

TEST(SimOperatorDevice, FaultInjectionFailsReadAndWrite) {
  SimOperatorConfig cfg;
  cfg.fault_at_tick = 10;
  SimOperatorDevice dev(cfg);
  DeviceState s;
  for (int i = 1; i < 10; ++i) {
    ASSERT_TRUE(dev.read(s));
    ASSERT_TRUE(dev.write(Eigen::Vector3d::Zero()));
  }
  EXPECT_FALSE(dev.read(s));
  EXPECT_FALSE(dev.write(Eigen::Vector3d::Zero()));
}

TEST(SimOperatorDevice, ReadAndWriteDoNotAllocate) {
  SimOperatorDevice dev;
  DeviceState s;
  test::AllocationCounter counter;
  for (int i = 0; i < 5000; ++i) {
    dev.read(s);
    dev.write(wall_force(s, -0.03));
  }
  EXPECT_EQ(counter.count(), 0u);
}

TEST(SimOperatorDevice, ConfigIsValidated) {
  SimOperatorConfig c;
  c.tick_s = 0.0;
  EXPECT_THROW(SimOperatorDevice{c}, ConfigError);
  c = {};
  c.press_force_n = 9.0;  // above the Falcon's 8 N
  EXPECT_THROW(SimOperatorDevice{c}, ConfigError);
  c = {};
  c.hand_mass_kg = 0.0;
  EXPECT_THROW(SimOperatorDevice{c}, ConfigError);
  c = {};
  c.hand_stiffness_n_per_m = 1e6;  // unstable at 1 kHz
  EXPECT_THROW(SimOperatorDevice{c}, ConfigError);
  DeviceSpec bad;
  bad.workspace_max = bad.workspace_min;
  EXPECT_THROW((SimOperatorDevice{SimOperatorConfig{}, bad}), ConfigError);
}

// The full loop of the haptic thread: device (device frame) → world = device + offset → proxy → force → device.
// The press script waits to see what it presses on: the hand stays put until a target is shown (the master
// shows its first object), then approaches it; with nothing shown it starts after 3 s (a scene without objects).
TEST(SimOperatorDevice, ThePressScriptWaitsForATargetBeforeItMoves) {
  SimOperatorDevice shown{SimOperatorConfig{}}, none{SimOperatorConfig{}};
  DeviceState s;
  ASSERT_TRUE(shown.read(s));
  const Eigen::Vector3d start = s.position;
  for (int i = 0; i < 1000; ++i) {  // 1 s without a target: still
    ASSERT_TRUE(shown.read(s));
    ASSERT_TRUE(shown.write(Eigen::Vector3d::Zero()));
  }
  EXPECT_LT((s.position - start).norm(), 1e-4) << "moved before anything was shown";
  shown.show_target(Eigen::Vector3d(0.02, 0.0, -0.03));
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(shown.read(s));
    ASSERT_TRUE(shown.write(Eigen::Vector3d::Zero()));
  }
  EXPECT_GT(s.position.x(), start.x() + 0.005) << "did not approach the shown target";
  for (int i = 0; i < 3500; ++i) {
    ASSERT_TRUE(none.read(s));
    ASSERT_TRUE(none.write(Eigen::Vector3d::Zero()));
  }
  EXPECT_LT(s.position.z(), start.z() - 0.005) << "with nothing shown it starts after the wait";
}

TEST(SimOperatorDevice, PressesUntilTargetForce) {
  PhysicsWorld world;
  // Box top at z = 0.02 in the world, i.e. −0.03 in the device frame.
  Pose box_pose;
  box_pose.position = Eigen::Vector3d(0.0, 0.0, 0.01);
  world.add(PhysicsWorld::prepare_box(1, Eigen::Vector3d(0.08, 0.08, 0.02), 0.5, 0.5, 0.0, box_pose));
  GodObjectProxy proxy;
  SimOperatorConfig cfg;
  SimOperatorDevice dev(cfg);
  const Eigen::Vector3d offset(0.0, 0.0, 0.05);
  const double r = proxy.config().radius_m;
  dev.show_target(Eigen::Vector3d(-0.01, 0.0, 0.02 + r) - offset);  // where the proxy centre touches the top

  std::vector<SimPhase> transitions{dev.phase()};
  double hold_force_sum = 0.0;
  int hold_samples = 0;
  double slide_min_fz = 1e9;
  double slide_max_fz = -1e9;
  double slide_start_x = 0.0;
  double slide_end_x = 0.0;
  int contact_box_ticks = 0;
  double cycle_force = 0.0;
  DeviceState s;
  for (int i = 0; i < 20000 && dev.cycles() < 2; ++i) {
    ASSERT_TRUE(dev.read(s));
    const ProxyOutput out = proxy.update(world, s.position + offset, s.velocity);
    if (out.contact_id == 1) ++contact_box_ticks;
    const SimPhase before = dev.phase();
    ASSERT_TRUE(dev.write(out.force));
    world.step();
    if (dev.phase() != before) {
      transitions.push_back(dev.phase());
      if (dev.phase() == SimPhase::Slide) slide_start_x = out.proxy_position.x();
      if (before == SimPhase::Slide) slide_end_x = out.proxy_position.x();
    }
    // The last 0.2 s of Hold: the force has settled at the cycle's press force.
    if (dev.phase() == SimPhase::Hold && dev.cycles() == 0 && dev.phase_time_s() >= cfg.hold_s - 0.2) {
      hold_force_sum += out.force.z();
      ++hold_samples;
      cycle_force = dev.cycle_press_force_n();
    }
    if (dev.phase() == SimPhase::Slide && dev.cycles() == 0) {
      slide_min_fz = std::min(slide_min_fz, out.force.z());
      slide_max_fz = std::max(slide_max_fz, out.force.z());
    }
    if (dev.cycles() == 0) {
      ASSERT_LE(out.force.norm(), dev.spec().max_force_n);
    }
  }
  ASSERT_GE(dev.cycles(), 1u) << "the script never completed a cycle";
  const std::vector<SimPhase> expected{SimPhase::Approach, SimPhase::Press, SimPhase::Hold, SimPhase::Slide,
                                       SimPhase::Lift,     SimPhase::Approach};
  ASSERT_GE(transitions.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(transitions[i], expected[i]) << i;
  EXPECT_EQ(dev.aborted_presses(), 0u);
  EXPECT_GT(contact_box_ticks, 500);
  ASSERT_GT(hold_samples, 100);
  // This cycle's force is the configured one within ±variation.
  EXPECT_NEAR(cycle_force, cfg.press_force_n, cfg.press_force_n * cfg.variation);
  EXPECT_NEAR(hold_force_sum / hold_samples, cycle_force, 0.03 * cycle_force);
  // While sliding the force controller keeps the press within ±30 %.
  EXPECT_GT(slide_min_fz, 0.7 * cycle_force);
  EXPECT_LT(slide_max_fz, 1.3 * cycle_force);
  EXPECT_NEAR(slide_end_x - slide_start_x, cfg.slide_distance_m, cfg.slide_distance_m * (cfg.variation + 0.1));
}

}  // namespace
}  // namespace mmt::master
