// ModelErrorMeter: the model against the truth carried to now with its own velocity, judged only while the truth
// stream is live, the "final" error once the true object rested 0.5 s, and the model's own displacement.
#include "domains/master/node/model_error.hpp"

#include <gtest/gtest.h>

#include "domains/master/model/physics_world.hpp"

namespace mmt::master {
namespace {

constexpr Nanos kMs = 1'000'000;

Pose at_x(double x) {
  Pose p;
  p.position = {x, 0.0, 0.03};
  return p;
}

struct Scene {
  ModelMailbox mailbox;
  TruthBoard truth;
  ModelErrorMeter meter{"", 0.2};
  std::uint64_t seq = 0;
  Scene() {
    EXPECT_TRUE(mailbox.add_object(7, PhysicsWorld::prepare_box(7, Eigen::Vector3d(0.2, 0.1, 0.06), 0.3, 0.5, 0.0,
                                                                at_x(0.0))).has_value());
  }
  // The model at `model_x`; the truth at `truth_x` moving at `truth_v` (m/s), captured `age_ms` before `now_ms`.
  void sample(Nanos now_ms, double model_x, double truth_x, double truth_v = 0.0, Nanos age_ms = 0,
              bool new_truth = true) {
    mailbox.model(0).store(PoseSample::from(at_x(model_x)));
    if (new_truth)
      truth.slot(0).store(PoseSample::from(at_x(truth_x), Eigen::Vector3d(truth_v, 0, 0), Eigen::Vector3d::Zero(),
                                           (now_ms - age_ms) * kMs, ++seq));
    meter.measure(mailbox, truth, -1, now_ms * kMs);
  }
};

TEST(ModelErrorMeter, CarriesTheTruthToNowWithItsVelocity) {
  Scene s;
  // The truth was at 0.10 m 50 ms ago, moving at 0.2 m/s: now it is at 0.11 m, where the model is.
  s.sample(1000, 0.110, 0.100, 0.2, 50);
  ASSERT_EQ(s.meter.error_um().count(), 1u);
  EXPECT_LT(s.meter.error_um().max(), 5);  // µm
  s.sample(1004, 0.120, 0.100, 0.0, 0);
  EXPECT_NEAR(static_cast<double>(s.meter.error_um().max()), 20000.0, 5.0);
}

TEST(ModelErrorMeter, AStoppedOrOldTruthJudgesNothing) {
  Scene s;
  s.sample(1000, 0.0, 0.0, 0.0, 300);  // older than 0.2 s
  EXPECT_EQ(s.meter.error_um().count(), 0u);
  EXPECT_EQ(s.meter.stale(), 1u);
  s.sample(2000, 0.0, 0.0);
  s.sample(2200, 0.05, 0.0, 0.0, 0, false);  // no new truth for 200 ms: the stream stopped
  EXPECT_EQ(s.meter.error_um().count(), 1u);
  EXPECT_EQ(s.meter.stale(), 2u);
}

TEST(ModelErrorMeter, TheFinalErrorIsTakenOnceTheTrueObjectRestedHalfASecond) {
  Scene s;
  for (Nanos t = 0; t < 400; t += 4) s.sample(t, 0.002, 0.0);
  EXPECT_FALSE(s.meter.final_error(0).valid);  // resting 0.4 s only
  for (Nanos t = 400; t < 700; t += 4) s.sample(t, 0.003, 0.0);
  ASSERT_TRUE(s.meter.final_error(0).valid);
  EXPECT_NEAR(s.meter.final_error(0).mm, 3.0, 1e-6);
  for (Nanos t = 700; t < 1000; t += 4) s.sample(t, 0.003, 0.001 * static_cast<double>(t - 700) / 4.0);  // moving again
  EXPECT_NEAR(s.meter.final_error(0).mm, 3.0, 1e-6);  // kept from the last rest, not taken while it moves
  EXPECT_NEAR(s.meter.model_displacement_m(0), 0.001, 1e-9);  // from its first sample (2 mm) to its last
}

}  // namespace
}  // namespace mmt::master
