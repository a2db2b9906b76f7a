// mmt-bench-haptic: figures of the master's haptic path, for issue 5's targets (reported, never enforced):
//   loop     HapticLoop::run on CLOCK_MONOTONIC for --seconds with 10 boxes, the simulated operator pressing and
//            30 Hz pose corrections from another thread: period error (wake-up lateness) p50/p99/max, the
//            largest gap between ticks, overruns, and the tick's compute time (target: p99 <= 200 us, no gap
//            over 5 ms);
//   compute  GodObjectProxy::update + PhysicsWorld::step alone, 10 boxes, proxy in contact (target p99 <= 200 us);
//   continuity  pressing at 3 N, corrections of 20 mm (sideways, up into the device) and 10°: the largest
//            per-tick |ΔF| beside the allowed max(0.1 N, 10 % |F|), and the largest |F|;
//   penetration  seeded random device paths through the 10 boxes while corrections move them: the deepest
//            overlap of the proxy sphere with any surface (target <= 0.1 mm).
// Prints a table; --json FILE writes the same figures.
#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include "common/cli.hpp"
#include "common/histogram.hpp"
#include "common/main_support.hpp"
#include "common/summary.hpp"
#include "common/time.hpp"
#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/devices/sim_device.hpp"

namespace mmt::bench {
namespace {

using master::GodObjectProxy;
using master::HapticLoop;
using master::ModelMailbox;
using master::PhysicsWorld;
using master::PoseSample;
using master::ProxyConfig;
using master::WorkspaceMapping;

constexpr int kObjects = 10;

Pose box_pose(int i) {
  Pose p;
  p.position = Eigen::Vector3d(-0.3 + 0.15 * (i % 5), i < 5 ? 0.0 : 0.2, 0.03);
  return p;
}

std::unique_ptr<master::PreparedBody> box(int i) {
  return PhysicsWorld::prepare_box(static_cast<std::uint32_t>(i + 1), Eigen::Vector3d(0.1, 0.08, 0.06), 0.3, 0.5, 0.0,
                                   box_pose(i));
}

ProxyConfig proxy_config() { return ProxyConfig{.static_friction = 0.3, .dynamic_friction = 0.2}; }

nlohmann::json bench_loop(double seconds, int rt_priority) {
  ModelMailbox mailbox;
  for (int i = 0; i < kObjects; ++i) mailbox.add_object(static_cast<std::uint32_t>(i + 1), box(i));
  PhysicsWorld world;
  GodObjectProxy proxy(proxy_config());
  master::SimOperatorDevice device;
  WorkspaceMapping mapping;
  HapticLoop loop(world, proxy, device, mailbox, mapping);
  std::atomic<bool> stop{false};
  // 30 Hz tracked poses with 1 mm of noise, like the controlled side.
  std::thread poses([&] {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 0.001);
    std::uint64_t seq = 0;
    while (!stop.load()) {
      for (int i = 0; i < kObjects; ++i) {
        Pose p = box_pose(i);
        p.position += Eigen::Vector3d(noise(rng), noise(rng), 0.0);
        mailbox.target(i).store(PoseSample::from(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), wall_now_ns(), ++seq));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(33));
    }
  });
  std::thread haptic([&] { loop.run(1000.0, rt_priority, stop); });
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  stop = true;
  haptic.join();
  poses.join();
  const auto& ls = loop.loop_stats();
  return {{"seconds", seconds},
          {"ticks", loop.stats().ticks},
          {"realtime", loop.realtime_status().empty() ? "SCHED_FIFO" : loop.realtime_status()},
          {"period_error_us", stats_json(ls.wake_late_ns, 1e-3)},
          {"period_us", stats_json(loop.stats().period_ns, 1e-3)},
          {"compute_us", stats_json(ls.compute_ns, 1e-3)},
          {"overruns", ls.overruns},
          {"contact_ticks", loop.stats().contact_ticks}};
}

nlohmann::json bench_compute(int ticks) {
  PhysicsWorld world;
  for (int i = 0; i < kObjects; ++i) world.add(box(i));
  for (int i = 0; i < kObjects; ++i) world.set_target(i, box_pose(i), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  GodObjectProxy proxy(proxy_config());
  Histogram ns;
  const Eigen::Vector3d top = box_pose(0).position + Eigen::Vector3d(0, 0, 0.03);
  for (int i = 0; i < ticks; ++i) {
    // Pressing 4 mm into box 1 and sliding around on it.
    const Eigen::Vector3d x = top + Eigen::Vector3d(0.03 * std::sin(i * 0.002), 0.02 * std::cos(i * 0.003), 0.001);
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = proxy.update(world, x);
    world.apply_force(out.contact_id, -out.force, out.contact_point);
    world.step();
    const auto t1 = std::chrono::steady_clock::now();
    if (i >= 1000) ns.record(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
  }
  return {{"ticks", ns.count()}, {"objects", kObjects}, {"compute_us", stats_json(ns, 1e-3)}};
}

// Holds the device still (3 N into a box top) and records the forces it receives.
class HeldDevice final : public master::HapticDevice {
 public:
  const master::DeviceSpec& spec() const override { return spec_; }
  bool read(master::DeviceState& s) override {
    s.position = position;
    s.velocity.setZero();
    return true;
  }
  bool write(const Eigen::Vector3d& f) override {
    force = f;
    return true;
  }
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();

 private:
  master::DeviceSpec spec_;
};

nlohmann::json bench_continuity(const char* name, const Pose& correction) {
  ModelMailbox mailbox;
  mailbox.add_object(1, box(0));
  PhysicsWorld world(master::PhysicsConfig{.pushable = false});
  GodObjectProxy proxy(proxy_config());
  HeldDevice device;
  WorkspaceMapping mapping;
  mapping.scale = 1.0;
  mapping.offset_m.setZero();
  HapticLoop loop(world, proxy, device, mailbox, mapping);
  const ProxyConfig& pc = proxy.config();
  const Pose start = box_pose(0);
  device.position = start.position + Eigen::Vector3d(0.03, 0.0, 0.03 + pc.radius_m + pc.epsilon_m - 3.0 / pc.stiffness_n_per_m);
  Nanos now = 1'700'000'000'000'000'000;
  mailbox.target(0).store(PoseSample::from(start, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), now, 1));
  for (int i = 0; i < 300; ++i) loop.tick(now += 1'000'000);
  const double f0 = device.force.norm();
  Pose target = correction;
  target.position += start.position;
  mailbox.target(0).store(PoseSample::from(target, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), now, 2));
  Eigen::Vector3d previous = device.force;
  double worst_step = 0.0, worst_ratio = 0.0, max_force = 0.0;
  for (int i = 0; i < 1500; ++i) {
    loop.tick(now += 1'000'000);
    const double step = (device.force - previous).norm();
    worst_step = std::max(worst_step, step);
    worst_ratio = std::max(worst_ratio, step / std::max(0.1, 0.1 * previous.norm()));
    max_force = std::max(max_force, device.force.norm());
    previous = device.force;
  }
  return {{"case", name},
          {"force_before_n", f0},
          {"force_after_n", device.force.norm()},
          {"max_step_n", worst_step},
          {"max_step_over_allowed", worst_ratio},
          {"max_force_n", max_force}};
}

nlohmann::json bench_penetration(int seeds, int ticks) {
  PhysicsWorld world;
  for (int i = 0; i < kObjects; ++i) world.add(box(i));
  const double r = proxy_config().radius_m;
  double deepest = 0.0;
  std::uint64_t contact = 0, total = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::uniform_real_distribution<double> gx(-0.38, 0.38), gy(-0.06, 0.26), gz(-0.01, 0.08), jump(-0.005, 0.005);
    GodObjectProxy proxy(proxy_config());
    Eigen::Vector3d x(0.0, 0.1, 0.1), v = Eigen::Vector3d::Zero(), goal = x;
    for (int i = 0; i < ticks; ++i) {
      if (i % 600 == 0) goal = Eigen::Vector3d(gx(rng), gy(rng), gz(rng));
      v = 0.9 * v + 0.1 * (5.0 * (goal - x));
      if (v.norm() > 0.3) v *= 0.3 / v.norm();
      x += v * 1e-3;
      if (i % 33 == 0) {
        const int b = static_cast<int>(rng() % kObjects);
        Pose t = box_pose(b);
        t.position += Eigen::Vector3d(jump(rng), jump(rng), 0.0);
        t.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * jump(rng), Eigen::Vector3d::UnitZ()));
        world.set_target(b, t, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      }
      const auto out = proxy.update(world, x);
      world.apply_force(out.contact_id, -out.force, out.contact_point);
      deepest = std::max(deepest, world.penetration(r, out.proxy_position).depth_m);
      contact += out.in_contact ? 1 : 0;
      ++total;
      world.step();
    }
  }
  return {{"ticks", total}, {"contact_ticks", contact}, {"max_penetration_mm", deepest * 1e3}};
}

int run(int argc, char** argv) {
  double seconds = 10.0;
  int rt_priority = 80;
  std::string json_file;
  CliParser cli("mmt-bench-haptic", "Figures of the master's haptic loop, proxy, correction policy (issue 5).");
  cli.option("seconds", "S", &seconds, "duration of the real-time loop case", 1.0, 3600.0);
  cli.option("rt-priority", "P", &rt_priority, "SCHED_FIFO priority of the loop (0 = off)", 0, 99);
  cli.option("json", "FILE", &json_file, "also write the figures here");
  if (!cli.parse(argc, argv)) {
    std::fputs(cli.help().c_str(), stdout);
    return 0;
  }
  nlohmann::json j;
  j["loop"] = bench_loop(seconds, rt_priority);
  j["compute"] = bench_compute(20000);
  Pose sideways, up, tilt;
  sideways.position = Eigen::Vector3d(0.02, 0.0, 0.0);
  up.position = Eigen::Vector3d(0.0, 0.0, 0.02);
  tilt.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(-10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  j["continuity"] = {bench_continuity("20 mm sideways", sideways), bench_continuity("20 mm up", up),
                     bench_continuity("10 deg tilt", tilt)};
  j["penetration"] = bench_penetration(10, 5000);

  const auto& l = j["loop"];
  std::printf("haptic loop, 1 kHz, %d objects, %.0f s (%s):\n", kObjects, seconds, l["realtime"].get<std::string>().c_str());
  std::printf("  period error  p50 %7.1f us  p99 %7.1f us  max %8.1f us   (target p99 <= 200)\n",
              l["period_error_us"]["p50"].get<double>(), l["period_error_us"]["p99"].get<double>(),
              l["period_error_us"]["max"].get<double>());
  std::printf("  period        p50 %7.1f us  p99 %7.1f us  max %8.1f us   (target max gap <= 5000)\n",
              l["period_us"]["p50"].get<double>(), l["period_us"]["p99"].get<double>(), l["period_us"]["max"].get<double>());
  std::printf("  tick compute  p50 %7.1f us  p99 %7.1f us  max %8.1f us   overruns %llu\n",
              l["compute_us"]["p50"].get<double>(), l["compute_us"]["p99"].get<double>(),
              l["compute_us"]["max"].get<double>(), l["overruns"].get<unsigned long long>());
  const auto& c = j["compute"]["compute_us"];
  std::printf("proxy + physics, %d objects:  p50 %.1f us  p99 %.1f us  max %.1f us   (target p99 <= 200)\n", kObjects,
              c["p50"].get<double>(), c["p99"].get<double>(), c["max"].get<double>());
  for (const auto& k : j["continuity"])
    std::printf("correction %-15s at %.2f N: max |dF| per tick %.3f N (%.2f of allowed), max |F| %.2f N\n",
                k["case"].get<std::string>().c_str(), k["force_before_n"].get<double>(), k["max_step_n"].get<double>(),
                k["max_step_over_allowed"].get<double>(), k["max_force_n"].get<double>());
  std::printf("penetration: max %.4f mm over %llu ticks (%llu in contact)   (target <= 0.1)\n",
              j["penetration"]["max_penetration_mm"].get<double>(), j["penetration"]["ticks"].get<unsigned long long>(),
              j["penetration"]["contact_ticks"].get<unsigned long long>());
  if (!json_file.empty()) write_json_file(json_file, j);
  return 0;
}

}  // namespace
}  // namespace mmt::bench

int main(int argc, char** argv) { return mmt::run_main("bench-haptic", argc, argv, mmt::bench::run); }
