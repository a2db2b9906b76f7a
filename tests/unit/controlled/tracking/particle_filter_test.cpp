#include "domains/controlled/tracking/particle_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "common/error.hpp"
#include "domains/controlled/eval/metrics.hpp"
#include "domains/controlled/sim/synthetic_source.hpp"
#include "domains/controlled/eval/track_eval.hpp"
#include "tests/support/alloc_counter.hpp"

namespace mmt::controlled {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(KldBound, ReproducesFoxsFormulaAtTheUpperQuantile) {
  // z_{0.99} = 2.3263; Fox's bound for k = 10 bins, ε = 0.2 is 54.2 (the value PCL's Φ(z) mix-up turns into 30.5).
  const double z = normal_upper_quantile(0.01);
  EXPECT_NEAR(z, 2.3263, 1e-4);
  EXPECT_NEAR(kld_bound(10, 0.2, z), 54.2, 0.1);
  EXPECT_NEAR(kld_bound(100, 0.2, z), 337.0, 1.0);
  // Direct evaluation of Eq. 3.5 (corrected) for another point.
  const int k = 37;
  const double eps = 0.05, a = 2.0 / (9.0 * (k - 1));
  EXPECT_NEAR(kld_bound(k, eps, z), (k - 1) / (2 * eps) * std::pow(1 - a + std::sqrt(a) * z, 3), 1e-9);
  EXPECT_LT(kld_bound(10, 0.2, z), kld_bound(20, 0.2, z));  // more bins, more particles
}

TEST(QuaternionAverage, HandlesTheSignAndTheWrapAt180Degrees) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(179 * kDeg, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond b(Eigen::AngleAxisd(-179 * kDeg, Eigen::Vector3d::UnitZ()));
  Eigen::Quaterniond b_neg;
  b_neg.coeffs() = -b.coeffs();  // the same rotation, opposite sign
  const std::vector<Eigen::Quaterniond> q{a, b_neg};
  const std::vector<double> w{0.5, 0.5};
  const Eigen::Quaterniond m = average_quaternions(q, w, a, 2);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(180 * kDeg, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(m.angularDistance(expected), 1e-9);  // not 0° (what averaging Euler angles gives)
}

ParticleFilterConfig small_config(FilterKind kind) {
  ParticleFilterConfig c;
  c.kind = kind;
  c.max_particles = 300;
  c.threads = 1;
  return c;
}


EvalRun evaluate(Scenario scenario, const std::string& filter, int frames, int particles = 500) {
  SyntheticConfig sc;
  sc.scenario = scenario;
  SyntheticSource source(sc);
  EvalConfig c;
  c.tracker.filter = filter;
  c.tracker.particles = particles;
  c.tracker.threads = 1;
  c.frames = frames;
  return run_eval(source, c);
}

TEST(ParticleFilter, WeightsAreNormalised) {
  SyntheticConfig sc;
  SyntheticSource source(sc);
  Frame f = *source.next();
  ParticleFilterTracker pf(small_config(FilterKind::Basic));
  pf.reset(*f.truth_in_sensor);
  const auto points = sample_box_surface(sc.box_size_m, 0.01);
  Cloud scene;
  for (const auto& p : points->points) {
    const Eigen::Vector3d q = *f.truth_in_sensor * Eigen::Vector3d(p.x, p.y, p.z);
    scene.push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())));
  }
  pf.update(TrackerInput{scene, f.cloud.get(), &sc.intrinsics, 1});
  double sum = 0;
  for (int i = 0; i < pf.particle_count(); ++i) {
    EXPECT_GE(pf.weight(i), 0.0);
    sum += pf.weight(i);
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_EQ(pf.particle_count(), 300);
}

TEST(ParticleFilter, SameSeedGivesIdenticalOutputWhateverTheThreadCount) {
  auto run = [](int threads) {
    SyntheticConfig sc;
    sc.scenario = Scenario::Translate;
    SyntheticSource source(sc);
    EvalConfig c;
    c.tracker.particles = 300;
    c.tracker.threads = threads;
    c.frames = 40;
    return run_eval(source, c).estimates;
  };
  const auto a = run(1), b = run(1), c = run(2);
  ASSERT_EQ(a.size(), 40u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position) << i;
    EXPECT_EQ(a[i].position, c[i].position) << i;
    EXPECT_EQ(a[i].orientation.coeffs(), c[i].orientation.coeffs()) << i;
  }
}

TEST(ParticleFilter, KldAdaptsTheParticleCountBetweenItsBounds) {
  const EvalRun r = evaluate(Scenario::Static, "kld", 30, 2000);
  EXPECT_GE(r.particles.min(), 100);
  EXPECT_LE(r.particles.max(), 2000);
  EXPECT_LT(r.particles.mean(), 2000);  // a converged static belief needs fewer than the maximum
}

// Generous accuracy bounds (1 cm, 3°) keep CI stable on a noisy machine; the benchmark reports the real figures.
class FilterAccuracy : public ::testing::TestWithParam<std::string> {};

TEST_P(FilterAccuracy, TracksTheTranslatingBox) {
  const EvalRun r = evaluate(Scenario::Translate, GetParam(), 150);
  EXPECT_LT(r.metrics.trans_mean_mm, 10.0);
  EXPECT_LT(r.metrics.rot_mean_deg, 3.0);
  EXPECT_DOUBLE_EQ(r.metrics.success_rate, 1.0);
}

TEST_P(FilterAccuracy, TracksTheRotatingBox) {
  const EvalRun r = evaluate(Scenario::Rotate, GetParam(), 150);
  EXPECT_LT(r.metrics.trans_mean_mm, 10.0);
  EXPECT_LT(r.metrics.rot_mean_deg, 3.0);
}

INSTANTIATE_TEST_SUITE_P(AllFilters, FilterAccuracy, ::testing::Values("basic", "kld", "wa", "kld-wa", "kalman"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param;
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// The symmetric box: with a belief spread wide enough to hold the 180° twin (as after a re-initialisation), the
// basic filter's estimate draws on hypotheses around the twin, which fit exactly as well; the Kalman variant's
// gate admits none of them, and its orientation stays on the true pose.
TEST(ParticleFilter, KalmanRejectsTheSymmetricTwinThatTheBasicFilterWeighs) {
  SyntheticConfig sc;
  SyntheticSource source(sc);
  std::vector<Frame> frames;
  for (int i = 0; i < 15; ++i) frames.push_back(*source.next());
  struct Outcome {
    double twin_weight = 0;  // largest share of the estimate's weight within 45° of the twin, over the frames
    double worst_error = 0;  // rad, not symmetry-reduced: a flip counts
  };
  auto run = [&](FilterKind kind) {
    ParticleFilterConfig c = small_config(kind);
    c.max_particles = 1000;
    c.sigma_rotation_rad = 1.2;
    c.proposal_iterations = 0;  // the gate alone: the data-driven proposal would crowd the twin out of any filter
    ParticleFilterTracker pf(c);
    pf.reset(*frames[0].truth_in_sensor);
    VoxelGrid grid(0.01);
    FloorRemoval floor(FloorRemovalConfig{});
    Cloud down, obj;
    grid.filter(*frames[0].cloud, down);
    floor.learn(down);
    std::vector<std::uint8_t> keep;
    Outcome o;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      floor.mark_above(*frames[i].cloud, keep);
      grid.filter(*frames[i].cloud, keep, obj);
      const auto r = pf.update(TrackerInput{obj, frames[i].cloud.get(), &sc.intrinsics,
                                            static_cast<Nanos>(i) * 33'333'333});
      Pose twin = *frames[i].truth_in_sensor;
      twin.orientation = twin.orientation * Eigen::Quaterniond(0, 0, 0, 1);  // 180° about the box's z
      double w_twin = 0, w_all = 0;
      for (int k = 0; k < pf.particle_count(); ++k) {
        if (!pf.in_estimate(k)) continue;
        w_all += pf.weight(k);
        if (rotation_angle(pf.particle(k), twin) < 45 * kDeg) w_twin += pf.weight(k);
      }
      o.twin_weight = std::max(o.twin_weight, w_all > 0 ? w_twin / w_all : 0.0);
      o.worst_error = std::max(o.worst_error, rotation_angle(r.pose_in_sensor, *frames[i].truth_in_sensor));
    }
    return o;
  };
  const Outcome basic = run(FilterKind::Basic), kalman = run(FilterKind::Kalman);
  EXPECT_GT(basic.twin_weight, 0.05);
  EXPECT_EQ(kalman.twin_weight, 0.0);
  EXPECT_LT(kalman.worst_error, 10 * kDeg);
}

TEST(ParticleFilter, UpdateDoesNotAllocateAfterWarmUp) {
  SyntheticConfig sc;
  sc.scenario = Scenario::Translate;
  SyntheticSource source(sc);
  std::vector<Frame> frames;
  for (int i = 0; i < 8; ++i) frames.push_back(*source.next());
  // The Kalman variant twice: skipping the particles while its proposal fits (the default), and weighing them.
  for (const auto& [kind, early_out] : {std::pair{FilterKind::Kld, true}, std::pair{FilterKind::Kalman, true},
                                        std::pair{FilterKind::Kalman, false}}) {
  ParticleFilterConfig c = small_config(kind);
  c.threads = 2;
  c.early_out = early_out;
  ParticleFilterTracker pf(c);
  pf.reset(*frames[0].truth_in_sensor);
  VoxelGrid grid(0.01);
  FloorRemoval floor(FloorRemovalConfig{});
  Cloud down;
  grid.filter(*frames[0].cloud, down);
  ASSERT_TRUE(floor.learn(down));
  std::vector<Cloud> objects(frames.size());
  std::vector<std::uint8_t> keep;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    floor.mark_above(*frames[i].cloud, keep);
    grid.filter(*frames[i].cloud, keep, objects[i]);
  }
  for (std::size_t i = 0; i < 4; ++i)
    pf.update(TrackerInput{objects[i], frames[i].cloud.get(), &sc.intrinsics, static_cast<Nanos>(i) * 33'333'333});
  test::AllocationCounter allocations;
  for (std::size_t i = 4; i < frames.size(); ++i)
    pf.update(TrackerInput{objects[i], frames[i].cloud.get(), &sc.intrinsics, static_cast<Nanos>(i) * 33'333'333});
  EXPECT_EQ(allocations.count(), 0u) << filter_kind_name(kind) << (early_out ? " early out" : "");
  }
}

// The faster scenario (peaks 1.47 m/s, 14.5 m/s², up to 5 cm a frame), from detection: neither lost nor trailed.
TEST(ParticleFilter, KalmanKeepsTheFasterBoxWithoutLag) {
  const EvalRun r = evaluate(Scenario::Faster, "kalman", 90, 2000);
  EXPECT_DOUBLE_EQ(r.metrics.success_rate, 1.0);
  EXPECT_LT(r.metrics.trans_mean_mm, 3.0);
  EXPECT_LT(r.metrics.filter_delay_frames, 0.5);
}

// Issue 16's steadiness target on the still box, with the motion it must not lag behind in the same filter.
TEST(ParticleFilter, KalmanIsSteadyWhenStill) {
  const EvalRun r = evaluate(Scenario::Static, "kalman", 90, 2000);
  EXPECT_LT(r.metrics.static_jitter_mm, 0.3);
  EXPECT_LT(r.metrics.static_jitter_deg, 0.1);
}

// Past the faster scenario (a peak of 3 m/s, 10 cm a frame, with the minimum of 100 particles) the motion model
// alone no longer holds the box; the data-driven proposal does.
TEST(ParticleFilter, TheProposalIsWhatKeepsUpWithTheFasterBox) {
  SyntheticConfig sc;
  sc.scenario = Scenario::Faster;
  sc.faster_move_s = M_PI / 2 * sc.fast_distance_m / 3.0;  // peaks 3 m/s: 10 cm a frame
  const SyntheticScene scene(sc);
  PreprocessConfig pc;
  pc.leaf_m = 0.01;
  Preprocessor pre(pc);
  ASSERT_TRUE(pre.learn(*scene.render(0).cloud));
  auto worst = [&](int proposal_iterations) {
    ParticleFilterConfig c = small_config(FilterKind::Kalman);
    c.max_particles = c.min_particles = 100;
    c.proposal_iterations = proposal_iterations;
    ParticleFilterTracker pf(c);
    double worst_mm = 0;
    Cloud obj;
    StageTimes t;
    for (std::uint64_t i = 0; i < 60; ++i) {
      const Frame f = scene.render(i);
      if (i == 0) pf.reset(*f.truth_in_sensor);
      pre.process(*f.cloud, obj, t);
      const auto r = pf.update(TrackerInput{obj, f.cloud.get(), &sc.intrinsics, static_cast<Nanos>(i) * 33'333'333});
      worst_mm = std::max(worst_mm, 1e3 * translation_distance(r.pose_in_sensor, *f.truth_in_sensor));
    }
    return worst_mm;
  };
  const double with = worst(4), without = worst(0);
  EXPECT_LT(with, 5.0) << "without " << without;
  EXPECT_GT(without, 2 * with);
}

// The particle count follows the proposal's fit: the maximum when the belief is far off (a reset 15 cm behind the
// box, beyond the proposal's reach), the minimum once the proposal explains the points around it.
TEST(ParticleFilter, KalmanSpendsParticlesOnlyWhenTheProposalDoesNotFit) {
  SyntheticConfig sc;
  SyntheticSource source(sc);
  std::vector<Frame> frames;
  for (int i = 0; i < 4; ++i) frames.push_back(*source.next());
  VoxelGrid grid(0.01);
  FloorRemoval floor(FloorRemovalConfig{});
  Cloud down, obj;
  grid.filter(*frames[0].cloud, down);
  ASSERT_TRUE(floor.learn(down));
  std::vector<std::uint8_t> keep;
  // While the proposal fits, the early out weighs no particle (the proposal is the one hypothesis, 1), without it
  // the minimum are weighed; a start 15 cm off does not fit and gets the maximum either way.
  for (const bool early_out : {true, false}) {
    ParticleFilterConfig c = small_config(FilterKind::Kalman);
    c.max_particles = 1000;
    c.early_out = early_out;
    ParticleFilterTracker pf(c);
    const auto count = [&](std::size_t i) {
      floor.mark_above(*frames[i].cloud, keep);
      grid.filter(*frames[i].cloud, keep, obj);
      return pf.update(TrackerInput{obj, frames[i].cloud.get(), &sc.intrinsics, static_cast<Nanos>(i) * 33'333'333})
          .particles;
    };
    Pose off = *frames[0].truth_in_sensor;
    off.position.z() += 0.15;
    pf.reset(off);
    EXPECT_EQ(count(0), 1000) << early_out;
    pf.reset(*frames[0].truth_in_sensor);
    for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(count(i), early_out ? 1 : c.min_particles) << i;
  }
}

TEST(ParticleFilter, RejectsBadConfiguration) {
  ParticleFilterConfig c;
  c.max_particles = 5;
  EXPECT_THROW(ParticleFilterTracker{c}, ConfigError);
  EXPECT_THROW(parse_filter_kind("magic"), ConfigError);
}




}  // namespace
}  // namespace mmt::controlled
