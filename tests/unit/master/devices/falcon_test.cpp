// Novint Falcon: the 16-byte nibble frames, FTDI status stripping and frame re-synchronisation, and the delta
// kinematics (forward/inverse consistency, Jacobian against finite differences, τ = Jᵀ·F by virtual work).
#include "domains/master/devices/falcon.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "common/error.hpp"

namespace mmt::master {
namespace {

using falcon::Frame;

TEST(FalconProtocol, EncodesNibblesOffsetBy0x41LeastSignificantFirst) {
  falcon::Command c;
  c.motor = {0x1234, -1, 0};
  c.leds = falcon::kLedGreen;
  c.homing = true;
  const Frame f = falcon::encode(c);
  const Frame expected{'<',  0x45, 0x44, 0x43, 0x42, 0x50, 0x50, 0x50, 0x50,
                       0x41, 0x41, 0x41, 0x41, 0x41 + 2 + 8, 0x41, '>'};
  EXPECT_EQ(f, expected);
}

TEST(FalconProtocol, DecodesEncodersHomingAndButtons) {
  const Frame f{'<', 0x41 + 0xc, 0x41 + 0x3, 0x41, 0x41, 0x50, 0x50, 0x50, 0x50,
                0x41 + 1, 0x41, 0x41, 0x41 + 8, 0x41 + 7, 0x41 + 5, '>'};
  falcon::Input in;
  ASSERT_TRUE(falcon::decode(f, in));
  EXPECT_EQ(in.encoder, (std::array<std::int16_t, 3>{0x3c, -1, static_cast<std::int16_t>(0x8001)}));
  EXPECT_TRUE(in.all_homed());
  EXPECT_EQ(in.buttons, 5);
}

// A scripted Falcon whose USB transfers block until the test lets them go (a stalled or slow bus).
class GatedFalcon final : public falcon::Transport {
 public:
  bool write(std::span<const std::uint8_t> bytes) override {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return open_ || fail_; });
    std::copy(bytes.begin(), bytes.end(), last_written_.begin());
    ++writes_;
    return !fail_;
  }
  int read(std::span<std::uint8_t> out) override {
    std::unique_lock lock(m_);
    if (fail_) return -1;
    const Frame f{'<', 0x41 + 0xc, 0x41 + 0x3, 0x41, 0x41, 0x50, 0x50, 0x50, 0x50,
                  0x41 + 1, 0x41, 0x41, 0x41 + 8, 0x41 + 7, 0x41 + 5, '>'};
    std::copy(f.begin(), f.end(), out.begin());
    return static_cast<int>(f.size());
  }
  void open(bool v) {
    { std::lock_guard lock(m_); open_ = v; }
    cv_.notify_all();
  }
  void fail() {
    { std::lock_guard lock(m_); fail_ = true; }
    cv_.notify_all();
  }
  Frame last_written() {
    std::lock_guard lock(m_);
    return last_written_;
  }
  int writes() {
    std::lock_guard lock(m_);
    return writes_;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool open_ = false, fail_ = false;
  Frame last_written_{};
  int writes_ = 0;
};

// The haptic side of the I/O loop never waits for USB: with every transfer blocked, thousands of ticks' worth
// of commands and reads return; once the bus moves, the newest command goes out and the device's input comes in;
// an I/O error is reported, not hidden.
TEST(FalconIoLoop, TicksNeverWaitForUsbAndTheNewestCommandGoesOut) {
  GatedFalcon bus;
  falcon::IoLoop io(bus);
  falcon::Input in;
  std::uint64_t frames = 0;
  falcon::Command c;
  for (int i = 0; i < 5000; ++i) {  // 5 s of ticks while the bus is stalled
    c.motor = {static_cast<std::int16_t>(i), 0, 0};
    io.command(falcon::encode(c));
    EXPECT_FALSE(io.latest(in, frames));
  }
  EXPECT_EQ(bus.writes(), 0);
  bus.open(true);
  // latest() consumes the frame it reports: the spin keeps what it got instead of asking for a second one.
  bool got = false;
  for (int spin = 0; spin < 2000 && !(got = io.latest(in, frames)); ++spin)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(got);
  EXPECT_TRUE(in.all_homed());
  EXPECT_EQ(in.buttons, 5);
  EXPECT_EQ(bus.last_written(), falcon::encode(c));  // the newest command, not a queue of old ones
  EXPECT_FALSE(io.failed());
  bus.fail();
  for (int spin = 0; spin < 2000 && !io.failed(); ++spin) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE(io.failed());
}

TEST(FalconProtocol, RejectsBadFramingAndNibbles) {
  Frame f = falcon::encode(falcon::Command{});
  falcon::Input in;
  in.buttons = 9;
  Frame bad = f;
  bad[15] = 'x';
  EXPECT_FALSE(falcon::decode(bad, in));
  bad = f;
  bad[7] = 0x40;  // below the offset
  EXPECT_FALSE(falcon::decode(bad, in));
  bad = f;
  bad[3] = 0x52;  // above 0x41 + 15
  EXPECT_FALSE(falcon::decode(bad, in));
  EXPECT_EQ(in.buttons, 9);  // untouched
}

TEST(FalconProtocol, StripsTwoStatusBytesPerFtdiPacket) {
  std::vector<std::uint8_t> raw(70);
  for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = static_cast<std::uint8_t>(i);
  std::array<std::uint8_t, 128> out{};
  const std::size_t n = falcon::strip_ftdi_status(raw, out, 64);
  ASSERT_EQ(n, 66u);  // 62 from the first packet, 4 from the second
  EXPECT_EQ(out[0], 2);
  EXPECT_EQ(out[61], 63);
  EXPECT_EQ(out[62], 66);
  EXPECT_EQ(out[65], 69);
}

TEST(FalconProtocol, AssemblerResynchronisesAcrossSplitsAndGarbage) {
  falcon::Command c;
  c.motor = {100, -200, 300};
  const Frame f = falcon::encode(c);
  falcon::FrameAssembler a;
  Frame got{};
  std::vector<std::uint8_t> stream{0x13, 0x37, '<', 0x41, 0x41};  // garbage, then a truncated frame
  stream.insert(stream.end(), f.begin(), f.begin() + 7);
  EXPECT_EQ(a.feed(stream, got), 0);
  EXPECT_EQ(a.feed(std::span<const std::uint8_t>(f.data() + 7, f.size() - 7), got), 1);
  EXPECT_EQ(got, f);
  std::vector<std::uint8_t> two(f.begin(), f.end());
  c.motor[0] = 101;
  const Frame g = falcon::encode(c);
  two.insert(two.end(), g.begin(), g.end());
  EXPECT_EQ(a.feed(two, got), 2);
  EXPECT_EQ(got, g);  // the newest wins
}

TEST(FalconKinematics, HomeIsTheDeviceOrigin) {
  FalconKinematics k;
  const auto p = k.forward(Eigen::Vector3d::Constant(k.geometry().home_angle_rad));
  ASSERT_TRUE(p.has_value());
  EXPECT_LT(p->norm(), 1e-12);
}

TEST(FalconKinematics, InverseUndoesForwardAcrossTheWorkspace) {
  FalconKinematics k;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    if (p.norm() > 0.03) continue;  // the reachable workspace is roughly a ball around the centre
    const auto theta = k.inverse(p);
    ASSERT_TRUE(theta.has_value()) << p.transpose();
    const auto back = k.forward(*theta);
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((*back - p).norm(), 1e-9) << p.transpose();
  }
  EXPECT_FALSE(k.inverse(Eigen::Vector3d(0.0, 0.0, 1.0)).has_value());  // a metre away: out of reach
}

TEST(FalconKinematics, JacobianMatchesFiniteDifferences) {
  FalconKinematics k;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.03, -0.02, 0.01),
                                   Eigen::Vector3d(-0.03, 0.03, -0.03)}) {
    const Eigen::Vector3d theta = *k.inverse(p);
    const Eigen::Matrix3d j = *k.jacobian(theta);
    const double h = 1e-7;
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d tp = theta, tm = theta;
      tp[c] += h;
      tm[c] -= h;
      const Eigen::Vector3d column = (*k.forward(tp) - *k.forward(tm)) / (2 * h);
      EXPECT_LT((j.col(c) - column).norm(), 1e-6 * std::max(1.0, column.norm())) << p.transpose() << " col " << c;
    }
  }
}

TEST(FalconKinematics, TorquesDoTheSameVirtualWorkAsTheForce) {
  FalconKinematics k;
  const Eigen::Vector3d theta = *k.inverse(Eigen::Vector3d(0.01, 0.02, -0.015));
  const Eigen::Vector3d f(1.0, -2.0, 3.0);
  const Eigen::Vector3d tau = k.torques(theta, f);
  const Eigen::Vector3d dtheta(1e-6, -2e-6, 0.5e-6);
  const Eigen::Vector3d dx = *k.forward(theta + dtheta) - *k.forward(theta);
  EXPECT_NEAR(tau.dot(dtheta), f.dot(dx), 1e-9);  // τ·dθ = F·dx
}

TEST(FalconKinematics, CommandsKeepDirectionWhenLimited) {
  FalconKinematics k;
  const auto small = k.commands(Eigen::Vector3d(0.01, -0.02, 0.0));
  EXPECT_EQ(small, (std::array<std::int16_t, 3>{100, -200, 0}));
  const auto big = k.commands(Eigen::Vector3d(3.0, -1.5, 0.6));  // 10× over the limit on motor 0
  EXPECT_EQ(big[0], 3000);
  EXPECT_EQ(big[1], -1500);
  EXPECT_EQ(big[2], 600);
  EXPECT_EQ(k.commands(Eigen::Vector3d(NAN, 0, 0)), (std::array<std::int16_t, 3>{}));
}

TEST(FalconKinematics, EncoderCountsMapToAnglesAroundHome) {
  FalconKinematics k;
  const Eigen::Vector3d theta = k.angles({0, 2240, -1120});
  EXPECT_NEAR(theta[0], k.geometry().home_angle_rad, 1e-12);
  EXPECT_NEAR(theta[1], k.geometry().home_angle_rad + 1.0, 1e-12);
  EXPECT_NEAR(theta[2], k.geometry().home_angle_rad - 0.5, 1e-12);
  FalconGeometry bad;
  bad.upper_arm_m = 0.0;
  EXPECT_THROW(FalconKinematics{bad}, ConfigError);
}

}  // namespace
}  // namespace mmt::master
