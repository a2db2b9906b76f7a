#pragma once
// The thesis's particle-filter family (§3.5.1–3.5.4) over the 6-DoF pose of a known box, in our own code.
//  basic   SISR: resample the previous belief, perturb with Gaussian noise (σ per axis; rotations in the tangent
//          space), weigh with ObjectLikelihood (Eq. 3.3 + negative evidence), estimate = weighted mean (positions
//          averaged, quaternions averaged after sign alignment, so ±q and the ±180° wrap are handled).
//  kld     the same, but the particle count adapts per frame with Fox's KLD-sampling bound
//          n = (k−1)/(2ε)·{1 − 2/(9(k−1)) + √(2/(9(k−1)))·z_{1−δ}}³ over 6-D bins (Eq. 3.5 corrected).
//  wa      the estimate is a weighted average of the new estimate and the previous one carried forward by the
//          motion model (§3.5.3): steadier, a little slower.
//  kld-wa  both.
//  kalman  the previous belief, predicted with constant velocity, is the Kalman prediction; the particles are the
//          measurement. Particles beyond a Mahalanobis gate from the prediction are rejected before the estimate
//          (so a far pose that fits as well, like a box's 180° symmetric twin, cannot win), then prediction and
//          measurement are fused by an interacting-multiple-model filter (imm.hpp: still / moving), steady when
//          still and without lag when moving (§3.5.4, finished; thesis Inference 9). The particle count adapts:
//          the minimum while the proposal below fits the data, the maximum when it does not.
// All variants: a data-driven proposal — Gauss–Newton from the predicted pose, its reach annealed from 5 cm down
// to the likelihood's — places part of the particles where the data are, so fast objects (1.5 m/s) are neither
// lost nor trailed; a constant-velocity motion model moves part of the rest; weights are tempered adaptively so
// the effective sample size never collapses; the estimate is refined by a few robust Gauss–Newton steps on the
// data term (sub-particle accuracy, `refine_iterations`).
// Seeded and reproducible (a given seed and input give the same output, any thread count); buffers are
// preallocated to max_particles, and update() does not allocate after the first frames.
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/worker_pool.hpp"

#include "domains/controlled/tracking/object_likelihood.hpp"
#include "domains/controlled/tracking/imm.hpp"
#include "domains/controlled/tracking/tracker.hpp"

namespace mmt::controlled {

enum class FilterKind { Basic, Kld, Wa, KldWa, Kalman };
FilterKind parse_filter_kind(const std::string& name);  //!< ConfigError listing the names when unknown
const char* filter_kind_name(FilterKind k);

struct ParticleFilterConfig {
  FilterKind kind = FilterKind::Kalman;
  int max_particles = 2000;
  int min_particles = 100;                 //!< KLD lower bound
  double sigma_position_m = 0.015;         //!< sampling σ per axis (thesis §5.1: 15 mm)
  double sigma_rotation_rad = 0.05;        //!< sampling σ per axis, rad (≈ 2.9°)
  double motion_fraction = 0.5;            //!< share of particles moved by the constant-velocity model
  double target_ess_fraction = 0.2;        //!< tempering keeps the effective sample size at least this share
  int refine_iterations = 5;               //!< Gauss–Newton steps on the estimate; 0 = the pure particle filter
  // KLD-sampling (Fox 2003)
  double kld_epsilon = 0.2;                //!< bound on the KL divergence (PCL/thesis value)
  double kld_delta = 0.01;                 //!< 1 − confidence: z_{1−δ} is the upper δ quantile (PCL's 0.99)
  double kld_bin_position_m = 0.05;        //!< 6-D histogram bins: a few per axis across the sampled spread
  double kld_bin_rotation_rad = 0.1;
  // WA
  double wa_alpha = 0.5;                   //!< weight of the new estimate (1 = basic)
  // Kalman
  double kalman_gate_sigmas = 3.0;         //!< validation gate: this many innovation σ around the prediction…
  double kalman_gate_position_m = 0.03;    //!< …but never tighter than this (fast motion outruns the model)
  double kalman_gate_rotation_rad = 0.5;   //!< …or this: well inside the 90° that separates a box's twins
  ImmConfig imm;                            //!< the Kalman variant's still / moving fusion
  // Data-driven proposal (all variants)
  int proposal_iterations = 4;              //!< Gauss–Newton steps from the prediction before sampling; 0 = off
  double proposal_reach_m = 0.05;           //!< the first step's outlier distance, annealed to the likelihood's
  double proposal_fraction = 0.5;           //!< share of the particles sampled around the proposal
  double proposal_sigma_position_m = 0.003; //!< their σ per axis
  double proposal_sigma_rotation_rad = 0.015;
  bool adaptive_particles = true;           //!< kalman: min_particles while the proposal fits, else max_particles
  double confident_fit = 0.75;              //!< the proposal fits: of the points within 3 cm of it, this share within 1 cm
  //! kalman, adaptive: while the proposal fits, it is the measurement itself (refined as the particles' mean would
  //! be) and no particle is drawn or weighed — they would only average back onto it; the next frame that does not
  //! fit draws max_particles around it. false: min_particles are weighed about it as before.
  bool early_out = true;
  ObjectLikelihoodConfig likelihood;
  Symmetry symmetry = Symmetry::Box;       //!< axial: no particle is spent on the unobservable spin about its axis
  Eigen::Quaterniond symmetry_axes = Eigen::Quaterniond::Identity();  //!< the axis is their z, in the object frame
  std::uint64_t seed = 1;
  int threads = 2;
};

//! Wall time of the stages of the latest update(), ns (for benchmarks: the estimate never depends on them).
struct FilterStageTimes {
  std::int64_t predict_ns = 0;   //!< motion model and the Gauss–Newton proposal
  std::int64_t resample_ns = 0;  //!< drawing the new particle set
  std::int64_t weigh_ns = 0;     //!< the likelihood of every particle, and tempering
  std::int64_t refine_ns = 0;    //!< gate, weighted mean, Gauss–Newton refinement and the fusion
};

class ParticleFilterTracker final : public Tracker {
 public:
  explicit ParticleFilterTracker(const ParticleFilterConfig& config);
  ~ParticleFilterTracker() override;
  void reset(const Pose& initial_in_sensor) override;
  TrackResult update(const TrackerInput& input) override;
  std::string name() const override { return filter_kind_name(config_.kind); }

  //! The particles of the latest update (box poses in the sensor frame) and their normalised weights.
  int particle_count() const { return n_; }
  Pose particle(int i) const;
  double weight(int i) const { return weights_[static_cast<std::size_t>(i)]; }
  //! Whether particle i took part in the latest estimate (the Kalman variant's gate; always true otherwise).
  bool in_estimate(int i) const { return config_.kind != FilterKind::Kalman || gated_[static_cast<std::size_t>(i)]; }
  const ParticleFilterConfig& config() const { return config_; }
  const FilterStageTimes& stage_times() const { return times_; }
  //! The Kalman variant's probability that the object is moving (IMM), after the latest update.
  double moving_probability() const { return imm_.moving_probability(); }

 private:
  struct BinTable;

  int particle_budget(double proposal_fit) const;
  //! A rotation perturbation (sensor frame) without its unobservable part for an object at orientation `q`.
  Eigen::Vector3d observable(const Eigen::Vector3d& dr, const Eigen::Quaterniond& q) const;
  void gate(double dt);
  void sample(double dt, int budget);
  void weigh();
  Pose weighted_mean(const Pose& reference, bool gated) const;
  Pose kalman_fuse(const Pose& measured, double dt);

  ParticleFilterConfig config_;
  double kld_z_ = 0.0;  // z_{1−δ}
  ObjectLikelihood likelihood_;
  std::mt19937_64 rng_;
  // Particle sets (structure of arrays): current and previous.
  std::vector<Eigen::Vector3d> pos_, prev_pos_;
  std::vector<Eigen::Quaterniond> rot_, prev_rot_;
  std::vector<double> log_w_, weights_, prev_weights_, cumulative_;
  std::vector<std::uint8_t> gated_;
  std::unique_ptr<BinTable> bins_;
  int n_ = 0, prev_n_ = 0;
  Pose estimate_, predicted_, proposal_;
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();  // m/s, sensor frame
  Eigen::Vector3d spin_ = Eigen::Vector3d::Zero();      // rad/s, sensor frame
  Nanos last_stamp_ = 0;
  bool initialised_ = false;
  ImmPoseFilter imm_;
  FilterStageTimes times_;
  std::unique_ptr<WorkerPool> pool_;  // the likelihood's threads (config_.threads), created once
};

//! Fox's KLD-sampling bound: particles needed for k occupied bins, error ε, upper quantile z (= z_{1−δ}).
double kld_bound(int k, double epsilon, double z_upper);
//! The standard normal upper quantile z with P(Z > z) = p, e.g. p = 0.01 → 2.326.
double normal_upper_quantile(double p);
//! Weighted average of the first `count` unit quaternions (those with a non-zero `mask` entry, when given),
//! sign-aligned to `reference` (valid for concentrated sets); `reference` when the weights cancel.
Eigen::Quaterniond average_quaternions(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>& w,
                                       const Eigen::Quaterniond& reference, int count,
                                       const std::vector<std::uint8_t>* mask = nullptr);

}  // namespace mmt::controlled
