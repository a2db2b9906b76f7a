#include "domains/controlled/tracking/particle_filter.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

// Rotation vector (axis·angle, |θ| ≤ π) of a unit quaternion.
Pose advance(const Pose& p, const Eigen::Vector3d& v, const Eigen::Vector3d& w, double dt) {
  Pose out;
  out.position = p.position + v * dt;
  out.orientation = (so3_exp(w * dt) * p.orientation).normalized();
  return out;
}

}  // namespace

FilterKind parse_filter_kind(const std::string& n) {
  if (n == "basic") return FilterKind::Basic;
  if (n == "kld") return FilterKind::Kld;
  if (n == "wa") return FilterKind::Wa;
  if (n == "kld-wa") return FilterKind::KldWa;
  if (n == "kalman") return FilterKind::Kalman;
  throw ConfigError("unknown filter '" + n + "'; use one of basic|kld|wa|kld-wa|kalman|pcl-kld");
}

const char* filter_kind_name(FilterKind k) {
  switch (k) {
    case FilterKind::Basic: return "basic";
    case FilterKind::Kld: return "kld";
    case FilterKind::Wa: return "wa";
    case FilterKind::KldWa: return "kld-wa";
    case FilterKind::Kalman: return "kalman";
  }
  return "?";
}

double normal_upper_quantile(double p) {
  MMT_THROW_UNLESS(p > 0.0 && p < 1.0, "normal quantile: p must be in (0, 1)");
  // Bisection on the complementary CDF: exact to 1e-12, only called at configuration time.
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double kld_bound(int k, double epsilon, double z) {
  if (k < 2) return 1.0;
  const double a = 2.0 / (9.0 * (k - 1));
  const double b = 1.0 - a + std::sqrt(a) * z;
  return (k - 1) / (2.0 * epsilon) * b * b * b;
}

Eigen::Quaterniond average_quaternions(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>& w,
                                       const Eigen::Quaterniond& reference, int count,
                                       const std::vector<std::uint8_t>* mask) {
  Eigen::Vector4d acc = Eigen::Vector4d::Zero();
  for (int i = 0; i < count; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    if (mask && !(*mask)[idx]) continue;
    const double sign = q[idx].coeffs().dot(reference.coeffs()) < 0.0 ? -1.0 : 1.0;
    acc += w[idx] * sign * q[idx].coeffs();
  }
  if (acc.norm() < 1e-12) return reference;
  Eigen::Quaterniond out;
  out.coeffs() = acc.normalized();
  return out;
}

// Occupied-bin set for KLD sampling: open addressing with generation stamps, so clearing is O(1).
struct ParticleFilterTracker::BinTable {
  explicit BinTable(std::size_t capacity) {
    std::size_t n = 64;
    while (n < 2 * capacity) n <<= 1;
    keys.assign(n, 0);
    stamps.assign(n, 0);
  }
  void clear() { ++generation; }
  bool insert(std::uint64_t key) {  // true when the bin was empty
    const std::size_t mask = keys.size() - 1;
    std::size_t i = (key * 0x9E3779B97F4A7C15ull) >> 20 & mask;
    while (stamps[i] == generation) {
      if (keys[i] == key) return false;
      i = (i + 1) & mask;
    }
    stamps[i] = generation;
    keys[i] = key;
    return true;
  }
  std::vector<std::uint64_t> keys;
  std::vector<std::uint32_t> stamps;
  std::uint32_t generation = 1;
};

ParticleFilterTracker::ParticleFilterTracker(const ParticleFilterConfig& c)
    : config_(c), likelihood_(c.likelihood), rng_(c.seed), imm_(c.imm) {
  MMT_THROW_UNLESS(c.max_particles >= 10 && c.max_particles <= 1'000'000, "particles must be in [10, 1e6]");
  MMT_THROW_UNLESS(c.min_particles >= 2 && c.min_particles <= c.max_particles,
                   "min particles must be in [2, max particles]");
  MMT_THROW_UNLESS(c.sigma_position_m > 0.0 && c.sigma_rotation_rad > 0.0, "sampling sigmas must be > 0");
  MMT_THROW_UNLESS(c.motion_fraction >= 0.0 && c.motion_fraction <= 1.0, "motion fraction in [0, 1]");
  MMT_THROW_UNLESS(c.target_ess_fraction > 0.0 && c.target_ess_fraction <= 1.0, "target ESS fraction in (0, 1]");
  MMT_THROW_UNLESS(c.refine_iterations >= 0 && c.refine_iterations <= 100, "refine iterations in [0, 100]");
  MMT_THROW_UNLESS(c.kld_epsilon > 0.0 && c.kld_delta > 0.0 && c.kld_delta < 1.0, "KLD epsilon > 0, delta in (0,1)");
  MMT_THROW_UNLESS(c.kld_bin_position_m > 0.0 && c.kld_bin_rotation_rad > 0.0, "KLD bins must be > 0");
  MMT_THROW_UNLESS(c.wa_alpha > 0.0 && c.wa_alpha <= 1.0, "WA alpha in (0, 1]");
  MMT_THROW_UNLESS(c.kalman_gate_position_m > 0.0 && c.kalman_gate_rotation_rad > 0.0,
                   "Kalman gate floors must be > 0");
  MMT_THROW_UNLESS(c.kalman_gate_sigmas > 0.0, "Kalman gate sigmas must be > 0");
  MMT_THROW_UNLESS(c.proposal_iterations >= 0 && c.proposal_iterations <= 100, "proposal iterations in [0, 100]");
  MMT_THROW_UNLESS(c.proposal_reach_m >= 0.0 && c.proposal_fraction >= 0.0 && c.proposal_fraction <= 1.0 &&
                       c.proposal_sigma_position_m > 0.0 && c.proposal_sigma_rotation_rad > 0.0,
                   "proposal: reach >= 0, fraction in [0, 1], sigmas > 0");
  MMT_THROW_UNLESS(c.confident_fit > 0.0 && c.confident_fit <= 1.0, "confident fit in (0, 1]");
  MMT_THROW_UNLESS(c.threads >= 1 && c.threads <= 256, "threads in [1, 256]");
  pool_ = std::make_unique<WorkerPool>(c.threads);
  const auto n = static_cast<std::size_t>(c.max_particles);
  for (auto* v : {&pos_, &prev_pos_}) v->assign(n, Eigen::Vector3d::Zero());
  for (auto* v : {&rot_, &prev_rot_}) v->assign(n, Eigen::Quaterniond::Identity());
  for (auto* v : {&log_w_, &weights_, &prev_weights_, &cumulative_}) v->assign(n, 0.0);
  gated_.assign(n, 1);
  bins_ = std::make_unique<BinTable>(n);
  kld_z_ = normal_upper_quantile(c.kld_delta);
}

ParticleFilterTracker::~ParticleFilterTracker() = default;

Pose ParticleFilterTracker::particle(int i) const {
  Pose p;
  p.position = pos_[static_cast<std::size_t>(i)];
  p.orientation = rot_[static_cast<std::size_t>(i)];
  return p;
}

void ParticleFilterTracker::reset(const Pose& initial) {
  estimate_ = predicted_ = proposal_ = initial;
  velocity_.setZero();
  spin_.setZero();
  last_stamp_ = 0;
  n_ = config_.kind == FilterKind::Kld || config_.kind == FilterKind::KldWa ? config_.min_particles
                                                                              : config_.max_particles;
  for (int i = 0; i < n_; ++i) {
    pos_[static_cast<std::size_t>(i)] = initial.position;
    rot_[static_cast<std::size_t>(i)] = initial.orientation;
    weights_[static_cast<std::size_t>(i)] = 1.0 / n_;
  }
  imm_.reset(initial);
  initialised_ = true;
}

Eigen::Vector3d ParticleFilterTracker::observable(const Eigen::Vector3d& dr, const Eigen::Quaterniond& q) const {
  if (config_.symmetry != Symmetry::Axial) return dr;
  const Eigen::Vector3d axis = q * (config_.symmetry_axes * Eigen::Vector3d::UnitZ());  // its spin is not seen
  return dr - dr.dot(axis) * axis;
}

int ParticleFilterTracker::particle_budget(double proposal_fit) const {
  const bool adaptive = config_.kind == FilterKind::Kalman && config_.adaptive_particles && config_.proposal_iterations > 0;
  return adaptive && proposal_fit >= config_.confident_fit ? config_.min_particles : config_.max_particles;
}

void ParticleFilterTracker::sample(double dt, int budget) {
  std::swap(pos_, prev_pos_);
  std::swap(rot_, prev_rot_);
  std::swap(weights_, prev_weights_);
  prev_n_ = n_;
  double acc = 0.0;
  for (int i = 0; i < prev_n_; ++i) cumulative_[static_cast<std::size_t>(i)] = acc += prev_weights_[static_cast<std::size_t>(i)];

  const bool kld = config_.kind == FilterKind::Kld || config_.kind == FilterKind::KldWa;
  const double z = kld_z_;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, acc);
  const auto every = [](double share) {
    return share > 0 ? std::max(1, static_cast<int>(std::lround(1.0 / share))) : 0;
  };
  const int motion_every = every(config_.motion_fraction);
  const bool proposal = config_.proposal_iterations > 0;
  const int proposal_every = proposal ? every(config_.proposal_fraction) : 0;
  bins_->clear();
  int k = 0;
  int n = 0;
  for (; n < budget; ++n) {
    const auto i = static_cast<std::size_t>(n);
    if (n == 0 || (n == 1 && proposal)) {  // the prediction and the proposal themselves are always hypotheses
      const Pose& p = n == 0 ? predicted_ : proposal_;
      pos_[i] = p.position;
      rot_[i] = p.orientation;
    } else if (proposal_every > 0 && n % proposal_every == 0) {
      const Eigen::Vector3d dp(gauss(rng_), gauss(rng_), gauss(rng_));
      const Eigen::Vector3d dr = observable(Eigen::Vector3d(gauss(rng_), gauss(rng_), gauss(rng_)), proposal_.orientation);
      pos_[i] = proposal_.position + config_.proposal_sigma_position_m * dp;
      rot_[i] = (so3_exp(config_.proposal_sigma_rotation_rad * dr) * proposal_.orientation).normalized();
    } else {
      const double u = uniform(rng_);
      const auto parent = static_cast<std::size_t>(
          std::min<std::ptrdiff_t>(std::upper_bound(cumulative_.begin(), cumulative_.begin() + prev_n_, u) -
                                       cumulative_.begin(),
                                   prev_n_ - 1));
      const Eigen::Vector3d dp(gauss(rng_), gauss(rng_), gauss(rng_));
      const Eigen::Vector3d dr = observable(Eigen::Vector3d(gauss(rng_), gauss(rng_), gauss(rng_)), prev_rot_[parent]);
      pos_[i] = prev_pos_[parent] + config_.sigma_position_m * dp;
      rot_[i] = (so3_exp(config_.sigma_rotation_rad * dr) * prev_rot_[parent]).normalized();
      if (motion_every > 0 && n % motion_every == 0) {
        pos_[i] += velocity_ * dt;
        rot_[i] = (so3_exp(spin_ * dt) * rot_[i]).normalized();
      }
    }
    if (kld) {
      const Eigen::Vector3d rv = so3_log(rot_[i] * predicted_.orientation.conjugate());
      std::uint64_t key = 0;
      for (int a = 0; a < 3; ++a) {
        key = key * 1315423911ull + static_cast<std::uint64_t>(
                                        static_cast<std::int64_t>(std::floor(pos_[i][a] / config_.kld_bin_position_m)));
        key = key * 1315423911ull + static_cast<std::uint64_t>(
                                        static_cast<std::int64_t>(std::floor(rv[a] / config_.kld_bin_rotation_rad)));
      }
      if (bins_->insert(key)) ++k;
      if (n + 1 >= config_.min_particles && n + 1 >= kld_bound(k, config_.kld_epsilon, z)) {
        ++n;
        break;
      }
    }
  }
  n_ = n;
}

void ParticleFilterTracker::weigh() {
  const int n = n_;
  auto weigh_range = [this](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const auto idx = static_cast<std::size_t>(i);
      Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
      t.linear() = rot_[idx].toRotationMatrix().cast<float>();
      t.translation() = pos_[idx].cast<float>();
      log_w_[idx] = likelihood_.log_likelihood(t);
    }
  };
  // A few hundred particles take less time than waking a worker thread (tens of µs, far more when the machine is
  // busy): only larger sets are split.
  constexpr int kParallelFrom = 400;
  if (n < kParallelFrom) {
    weigh_range(0, n);
  } else {
    pool_->run(n, weigh_range);
  }
  // Temper: the largest β ≤ 1 keeping the effective sample size ≥ target share of n (bisection).
  double lmax = -1e300;
  for (int i = 0; i < n; ++i) lmax = std::max(lmax, log_w_[static_cast<std::size_t>(i)]);
  auto ess = [&](double beta) {
    double s = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const double w = std::exp(beta * (log_w_[static_cast<std::size_t>(i)] - lmax));
      s += w;
      s2 += w * w;
    }
    return s * s / s2;
  };
  const double target = config_.target_ess_fraction * n;
  double beta = 1.0;
  if (ess(1.0) < target) {
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 14; ++it) {
      const double mid = 0.5 * (lo + hi);
      (ess(mid) >= target ? lo : hi) = mid;
    }
    beta = std::max(lo, 1e-6);
  }
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    weights_[idx] = std::exp(beta * (log_w_[idx] - lmax));
    sum += weights_[idx];
  }
  for (int i = 0; i < n; ++i) weights_[static_cast<std::size_t>(i)] /= sum;
}

Pose ParticleFilterTracker::weighted_mean(const Pose& reference, bool gated) const {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double wsum = 0;
  for (int i = 0; i < n_; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    if (gated && !gated_[idx]) continue;
    p += weights_[idx] * pos_[idx];
    wsum += weights_[idx];
  }
  Pose out = reference;
  if (wsum <= 0) return out;
  out.position = p / wsum;
  out.orientation = average_quaternions(rot_, weights_, reference.orientation, n_, gated ? &gated_ : nullptr);
  return out;
}

void ParticleFilterTracker::gate(double /*dt*/) {
  // Validation gate per axis: gate·σ of the IMM's combined prediction, floored (fast motion outruns the model).
  double sig[6];
  for (int k = 0; k < 6; ++k) {
    const double floor = k < 3 ? config_.kalman_gate_position_m : config_.kalman_gate_rotation_rad;
    sig[k] = std::max(floor, config_.kalman_gate_sigmas * imm_.predicted_sigma(k));
  }
  for (int i = 0; i < n_; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    const Eigen::Vector3d dp = pos_[idx] - predicted_.position;
    const Eigen::Vector3d dr = so3_log(rot_[idx] * predicted_.orientation.conjugate());
    gated_[idx] = std::abs(dp.x()) <= sig[0] && std::abs(dp.y()) <= sig[1] && std::abs(dp.z()) <= sig[2] &&
                  std::abs(dr.x()) <= sig[3] && std::abs(dr.y()) <= sig[4] && std::abs(dr.z()) <= sig[5];
  }
}

TrackResult ParticleFilterTracker::update(const TrackerInput& input) {
  MMT_DEMAND(initialised_, "reset() the tracker before update()");
  using Clock = std::chrono::steady_clock;
  const auto ns = [](Clock::duration d) { return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count(); };
  const auto t0 = Clock::now();
  double dt = 1.0 / 30.0;
  if (last_stamp_ != 0 && input.capture_ns > last_stamp_) dt = std::clamp(to_seconds(input.capture_ns - last_stamp_), 1e-3, 0.5);
  last_stamp_ = input.capture_ns;
  const bool kalman = config_.kind == FilterKind::Kalman;
  predicted_ = kalman ? imm_.predict(dt, !input.touched) : advance(estimate_, velocity_, spin_, dt);
  TrackResult out;
  likelihood_.set_frame(input.object_points, input.frame, input.intrinsics);
  if (likelihood_.scene_points() < 3) {  // nothing to weigh: coast on the motion model
    estimate_ = kalman ? imm_.coast() : predicted_;
    out.pose_in_sensor = estimate_;
    times_ = FilterStageTimes{ns(Clock::now() - t0), 0, 0, 0};
    return out;
  }
  double fit = 0.0;
  proposal_ = predicted_;
  if (config_.proposal_iterations > 0) {
    proposal_ = likelihood_.refine(predicted_, config_.proposal_iterations, config_.proposal_reach_m,
                                   ObjectLikelihood::RefinePoints::All);
    fit = likelihood_.local_fit(proposal_, 0.01, 0.03, 20);
  }
  const auto t1 = Clock::now();
  const int budget = particle_budget(fit);
  // The early out also asks the negative evidence: a proposal that fits the points it sees but leaves model
  // surface in front of measured free space (a small box's unseen side drifting) is weighed against particles.
  const bool early_out = config_.early_out && budget == config_.min_particles && budget < config_.max_particles &&
                         likelihood_.free_space_misses(proposal_.isometry().cast<float>()) == 0;
  Pose mean = proposal_;
  auto t2 = t1, t3 = t1;
  if (early_out) {  // the proposal is the belief: one particle, which the next frame's draws descend from
    pos_[0] = proposal_.position;
    rot_[0] = proposal_.orientation;
    weights_[0] = 1.0;
    gated_[0] = 1;
    n_ = 1;
  } else {
    sample(dt, budget);
    t2 = Clock::now();
    weigh();
    t3 = Clock::now();
    bool gated = false;
    if (kalman) {
      gate(dt);
      gated = std::any_of(gated_.begin(), gated_.begin() + n_, [](std::uint8_t g) { return g != 0; });
    }  // everything outside the gate: the object really jumped; fall back to all particles
    mean = weighted_mean(predicted_, gated);
  }
  if (config_.refine_iterations > 0) mean = likelihood_.refine(mean, config_.refine_iterations);

  const Pose previous = estimate_;
  switch (config_.kind) {
    case FilterKind::Basic:
    case FilterKind::Kld:
      estimate_ = mean;
      break;
    case FilterKind::Wa:
    case FilterKind::KldWa:
      estimate_.position = config_.wa_alpha * mean.position + (1 - config_.wa_alpha) * predicted_.position;
      estimate_.orientation = predicted_.orientation.slerp(config_.wa_alpha, mean.orientation).normalized();
      break;
    case FilterKind::Kalman:
      estimate_ = imm_.update(mean);
      velocity_ = imm_.velocity();
      spin_ = imm_.spin();
      break;
  }
  if (!kalman) {
    const Eigen::Vector3d v = (estimate_.position - previous.position) / dt;
    const Eigen::Vector3d w = so3_log(estimate_.orientation * previous.orientation.conjugate()) / dt;
    velocity_ = 0.5 * v + 0.5 * velocity_;
    spin_ = 0.5 * w + 0.5 * spin_;
  }
  out.pose_in_sensor = estimate_;
  out.velocity = velocity_;
  out.spin = spin_;
  out.particles = n_;
  out.quality = likelihood_.inlier_fraction(estimate_, 0.01);
  times_ = FilterStageTimes{ns(t1 - t0), ns(t2 - t1), ns(t3 - t2), ns(Clock::now() - t3)};
  return out;
}

}  // namespace mmt::controlled
