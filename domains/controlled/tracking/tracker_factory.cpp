#include "domains/controlled/tracking/tracker_factory.hpp"

#include "common/error.hpp"

namespace mmt::controlled {

std::unique_ptr<Tracker> make_tracker(const TrackerSettings& s) {
  if (s.filter == "pcl-kld") {
    // As in the thesis (§5.1): KLD-adaptive, the given maximum particle count, the sampling covariance as step
    // noise; PCL's openni_tracking values for the rest.
    PclKldConfig c;
    c.box_size_m = s.box_size_m;
    c.leaf_m = s.leaf_m;
    c.max_particles = s.particles;
    c.initial_particles = std::min(c.initial_particles, s.particles);
    c.step_sigma_m = s.covariance_m;
    c.threads = s.threads;
    if (s.mesh) c.mesh = s.mesh->mesh;
    return std::make_unique<PclKldTracker>(c);
  }
  ParticleFilterConfig c;
  c.kind = parse_filter_kind(s.filter);
  c.max_particles = s.particles;
  c.min_particles = std::min(c.min_particles, s.particles);
  c.sigma_position_m = s.covariance_m;
  c.refine_iterations = s.refine_iterations;
  c.seed = s.seed;
  c.threads = s.threads;
  c.likelihood.box_size_m = s.box_size_m;
  c.likelihood.mesh = s.mesh;
  c.likelihood.floor = s.floor;
  c.symmetry = s.symmetry;
  c.symmetry_axes = s.symmetry_frame.orientation;
  return std::make_unique<ParticleFilterTracker>(c);
}

}  // namespace mmt::controlled
