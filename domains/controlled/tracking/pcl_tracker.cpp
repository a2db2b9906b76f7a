#include "domains/controlled/tracking/pcl_tracker.hpp"

#include <pcl/search/octree.h>
#include <pcl/tracking/approx_nearest_pair_point_cloud_coherence.h>
#include <pcl/tracking/distance_coherence.h>
#include <pcl/tracking/kld_adaptive_particle_filter_omp.h>

#include "common/error.hpp"
#include "domains/controlled/sensing/preprocess.hpp"

namespace mmt::controlled {

using Particle = pcl::tracking::ParticleXYZRPY;
using KldTracker = pcl::tracking::KLDAdaptiveParticleFilterOMPTracker<pcl::PointXYZ, Particle>;

namespace {
Pose to_pose(const Eigen::Affine3f& t) { return Pose::from_isometry(Eigen::Isometry3d(t.matrix().cast<double>())); }
}  // namespace

struct PclKldTracker::Impl {
  PclKldConfig config;
  KldTracker::Ptr tracker;
  Cloud::Ptr reference;
  Cloud::Ptr input = std::make_shared<Cloud>();
  Pose last;  // the previous estimate and its capture stamp, for the velocity
  Nanos last_stamp = 0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), spin = Eigen::Vector3d::Zero();
};

PclKldTracker::PclKldTracker(const PclKldConfig& c) : impl_(std::make_unique<Impl>()) {
  MMT_THROW_UNLESS(c.leaf_m >= 0.002 && c.leaf_m <= 0.05, "pcl-kld: leaf must be in [2, 50] mm");
  MMT_THROW_UNLESS(c.max_particles >= 10 && c.initial_particles >= 10 && c.initial_particles <= c.max_particles,
                   "pcl-kld: need 10 <= initial particles <= max particles");
  MMT_THROW_UNLESS(c.kld_delta > 0.0 && c.kld_delta < 1.0 && c.kld_epsilon > 0.0 && c.bin_size > 0.0,
                   "pcl-kld: delta in (0, 1), epsilon > 0, bin size > 0");
  MMT_THROW_UNLESS(c.step_sigma_m > 0.0 && c.max_distance_m > 0.0 && c.threads >= 1,
                   "pcl-kld: positive step sigma, max distance and threads");
  impl_->config = c;

  // Model cloud: the whole box surface in its centre frame, downsampled like the scene.
  VoxelGrid grid(c.leaf_m);
  impl_->reference = std::make_shared<Cloud>();
  Cloud::Ptr model = sample_box_surface(c.box_size_m, c.leaf_m / 3.0);
  if (c.mesh) {
    model = std::make_shared<Cloud>();
    for (const auto& p : sample_mesh_surface(*c.mesh, c.leaf_m / 3.0).points)
      model->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  grid.filter(*model, *impl_->reference);
}

PclKldTracker::~PclKldTracker() = default;

void PclKldTracker::reset(const Pose& initial) {
  const auto& c = impl_->config;
  impl_->last = initial;
  impl_->last_stamp = 0;
  impl_->velocity.setZero();
  impl_->spin.setZero();
  auto tracker = std::make_shared<KldTracker>(c.threads);
  const double var = c.step_sigma_m * c.step_sigma_m;
  std::vector<double> step_cov(6, var);
  for (int i = 3; i < 6; ++i) step_cov[static_cast<std::size_t>(i)] *= c.rotation_variance_factor;
  tracker->setStepNoiseCovariance(step_cov);
  tracker->setInitialNoiseCovariance(std::vector<double>(6, 1e-5));
  tracker->setInitialNoiseMean(std::vector<double>(6, 0.0));
  Particle bin;
  bin.x = bin.y = bin.z = bin.roll = bin.pitch = bin.yaw = static_cast<float>(c.bin_size);
  tracker->setBinSize(bin);
  tracker->setMaximumParticleNum(c.max_particles);
  tracker->setParticleNum(c.initial_particles);
  tracker->setDelta(c.kld_delta);
  tracker->setEpsilon(c.kld_epsilon);
  tracker->setIterationNum(1);
  tracker->setResampleLikelihoodThr(0.0);
  tracker->setUseNormal(false);

  auto coherence = std::make_shared<pcl::tracking::ApproxNearestPairPointCloudCoherence<pcl::PointXYZ>>();
  auto distance = std::make_shared<pcl::tracking::DistanceCoherence<pcl::PointXYZ>>();
  distance->setWeight(c.coherence_weight);
  coherence->addPointCoherence(distance);
  coherence->setSearchMethod(std::make_shared<pcl::search::Octree<pcl::PointXYZ>>(c.leaf_m));
  coherence->setMaximumDistance(c.max_distance_m);
  tracker->setCloudCoherence(coherence);

  tracker->setReferenceCloud(impl_->reference);
  tracker->setTrans(Eigen::Affine3f(initial.isometry().matrix().cast<float>()));
  impl_->tracker = tracker;
}

TrackResult PclKldTracker::update(const TrackerInput& input) {
  const Cloud& object_points = input.object_points;
  MMT_DEMAND(impl_->tracker != nullptr, "reset() the tracker before update()");
  TrackResult out;
  if (object_points.empty()) {  // nothing to weigh: keep the last estimate
    out.pose_in_sensor = to_pose(impl_->tracker->toEigenMatrix(impl_->tracker->getResult()));
    return out;
  }
  *impl_->input = object_points;
  impl_->tracker->setInputCloud(impl_->input);
  impl_->tracker->compute();
  const Particle result = impl_->tracker->getResult();
  out.pose_in_sensor = to_pose(impl_->tracker->toEigenMatrix(result));
  // PCL's tracker keeps no velocity: differences of its estimates between capture stamps, smoothed (α = 0.5).
  if (impl_->last_stamp > 0 && input.capture_ns > impl_->last_stamp) {
    const double dt = to_seconds(input.capture_ns - impl_->last_stamp);
    impl_->velocity = 0.5 * (out.pose_in_sensor.position - impl_->last.position) / dt + 0.5 * impl_->velocity;
    impl_->spin = 0.5 * so3_log(out.pose_in_sensor.orientation * impl_->last.orientation.conjugate()) / dt +
                  0.5 * impl_->spin;
  }
  impl_->last = out.pose_in_sensor;
  impl_->last_stamp = input.capture_ns;
  out.velocity = impl_->velocity;
  out.spin = impl_->spin;
  out.particles = static_cast<int>(impl_->tracker->getParticles()->size());
  out.quality = box_surface_fit(object_points, impl_->config.box_size_m, out.pose_in_sensor);
  return out;
}

}  // namespace mmt::controlled
