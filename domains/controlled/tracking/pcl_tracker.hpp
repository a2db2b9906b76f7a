#pragma once
// PCL's KLD-adaptive particle filter (KLDAdaptiveParticleFilterOMPTracker, ParticleXYZRPY state) with the
// ApproxNearestPair + Distance coherence of the thesis (Eq. 3.3), kept as the reference baseline. Known PCL
// limitations (see ../shared/reference/tracking-facts.md): it cannot be seeded (runs are not reproducible), its KLD
// bound uses Φ(z) instead of the quantile, and its likelihood is in effect an inlier count. The thesis's 20 mm
// leaf leaves too few model points for it (17 mm worst error on translate), and 10 mm costs 45-60 ms a frame on 2
// cores, so the default leaf here is 15 mm: 30 Hz at ~4 mm mean error (README, "Tracking baseline").
#include "domains/controlled/sensing/library_box.hpp"
#include <memory>

#include "domains/controlled/sensing/mesh.hpp"
#include "domains/controlled/tracking/tracker.hpp"

namespace mmt::controlled {

struct PclKldConfig {
  Eigen::Vector3d box_size_m = library_box_size_m();  //!< the tracked box, full edges
  std::shared_ptr<const TriangleMesh> mesh;      //!< or a mesh object: its surface is the model cloud
  double leaf_m = 0.015;                         //!< model (and expected scene) downsampling leaf
  int max_particles = 500;                       //!< KLD upper bound
  int initial_particles = 300;
  double kld_delta = 0.99;
  double kld_epsilon = 0.2;
  double bin_size = 0.1;                         //!< KLD histogram bin, m and rad
  double step_sigma_m = 0.015;                   //!< per-frame translation noise σ (thesis: 15 mm)
  double rotation_variance_factor = 40.0;        //!< rotation variance = factor·σ², rad² (PCL's openni_tracking)
  double max_distance_m = 0.01;                  //!< nearest-pair gate of the coherence
  double coherence_weight = 1.0;                 //!< w of Eq. 3.3, m⁻²
  int threads = 2;
};

class PclKldTracker final : public Tracker {
 public:
  explicit PclKldTracker(const PclKldConfig& config);
  ~PclKldTracker() override;
  void reset(const Pose& initial_in_sensor) override;
  TrackResult update(const TrackerInput& input) override;
  std::string name() const override { return "pcl-kld"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmt::controlled
