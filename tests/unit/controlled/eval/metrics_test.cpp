// The evaluation metrics (mmt-track-eval): translation/rotation errors over the box's symmetries, the filtering
// delay and the static jitter, on constructed estimate/truth sequences.
#include "domains/controlled/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mmt::controlled {
namespace {

TEST(Metrics, PerfectEstimatesScorePerfectly) {
  std::vector<Pose> truth;
  for (int i = 0; i < 30; ++i) {
    Pose p;
    p.position = {0.01 * i, 0.0, 1.0};
    truth.push_back(p);
  }
  const auto m = compute_metrics(truth, truth, Eigen::Vector3d(0.21, 0.09, 0.06));
  EXPECT_NEAR(m.trans_mean_mm, 0.0, 1e-9);
  EXPECT_NEAR(m.adds_auc, 1.0, 0.011);  // AUC over 1..100 mm thresholds
  EXPECT_DOUBLE_EQ(m.success_rate, 1.0);
  EXPECT_NEAR(m.filter_delay_frames, 0.0, 1e-9);
}

TEST(Metrics, DelayedEstimatesShowTheirLagAndFlipsAreForgiven) {
  std::vector<Pose> truth, est;
  for (int i = 0; i < 60; ++i) {
    Pose p;
    p.position = {0.005 * i, 0.0, 1.0};
    truth.push_back(p);
  }
  for (int i = 0; i < 60; ++i) {
    Pose e = truth[static_cast<std::size_t>(std::max(0, i - 2))];  // two frames late
    e.orientation = Eigen::Quaterniond(0, 0, 0, 1);              // the 180° twin about z
    est.push_back(e);
  }
  const auto m = compute_metrics(est, truth, Eigen::Vector3d(0.21, 0.09, 0.06));
  EXPECT_NEAR(m.filter_delay_frames, 2.0, 0.05);
  EXPECT_NEAR(m.rot_mean_deg, 0.0, 1e-6);
  EXPECT_NEAR(m.trans_mean_mm, 10.0 * 58 / 60, 0.5);
}

TEST(Metrics, StaticJitterIsTheFrameToFrameChangeWhileTheTruthIsStill) {
  std::vector<Pose> truth(10), est(10);
  for (int i = 0; i < 10; ++i) est[static_cast<std::size_t>(i)].position = {i % 2 ? 0.001 : 0.0, 0.0, 0.0};
  const auto m = compute_metrics(est, truth, Eigen::Vector3d(0.21, 0.09, 0.06));
  EXPECT_EQ(m.static_pairs, 9);
  EXPECT_NEAR(m.static_jitter_mm, 1.0, 1e-9);
}

}  // namespace
}  // namespace mmt::controlled
