#include "domains/controlled/tracking/mesh_detection.hpp"

#include <cmath>

namespace mmt::controlled {

MeshPlacement place_mesh(std::shared_ptr<const MeshShape> shape, const OrientedBox& detected, const Plane& floor,
                         const Cloud& points, const Cloud* organized, const Intrinsics* intrinsics) {
  ObjectLikelihoodConfig c;
  c.mesh = shape;
  ObjectLikelihood likelihood(c);
  likelihood.set_frame(points, organized, intrinsics);
  const Eigen::Vector3d up = floor.normal.normalized();
  // A horizontal reference: the detected box's longest axis that is not along the normal.
  const Eigen::Matrix3d axes = detected.pose.orientation.toRotationMatrix();
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3 && ref.norm() < 0.5; ++k) ref = axes.col(k) - axes.col(k).dot(up) * up;
  ref.normalize();
  const Eigen::Vector3d centre = shape->mesh->bounds().center();
  MeshPlacement best;
  best.log_likelihood = -1e300;
  for (int turn = 0; turn < 8; ++turn) {
    const Eigen::Vector3d x = Eigen::AngleAxisd(turn * M_PI / 4, up) * ref;
    Eigen::Matrix3d r;
    r << x, up.cross(x), up;
    Pose candidate;
    candidate.orientation = Eigen::Quaterniond(r).normalized();
    candidate.position = detected.pose.position - candidate.orientation * centre;
    candidate = likelihood.refine(candidate, 10, 0.02);
    const double ll = likelihood.log_likelihood(candidate.isometry().cast<float>());
    if (ll > best.log_likelihood) best = {candidate, ll, likelihood.local_fit(candidate, 0.01, 0.03, 20)};
  }
  return best;
}

}  // namespace mmt::controlled
