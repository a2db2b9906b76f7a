#include "domains/controlled/tracking/mesh_detection.hpp"

#include <cmath>
#include <vector>

namespace mmt::controlled {
namespace {

// A mesh axis whose extent is the cluster's height within this may be the one standing up (the box detection's
// own size tolerance).
constexpr double kRestHeightToleranceM = 0.02;

// The mesh axes (0 x, 1 y, 2 z) it may rest with along the floor normal: those whose extent is the cluster's
// height, z first; z alone when none is. An axial mesh lying on its side needs one of x and y (the other is the
// same pose turned about its axis).
std::vector<int> upright_axes(const MeshShape& shape, double height_m) {
  const Eigen::Vector3d extent = shape.mesh->bounds().sizes();
  std::vector<int> axes;
  for (int k : {2, 0, 1}) {
    if (std::abs(extent[k] - height_m) > kRestHeightToleranceM) continue;
    if (k == 1 && shape.symmetry == Symmetry::Axial && !axes.empty() && axes.back() == 0) continue;
    axes.push_back(k);
  }
  if (axes.empty()) axes.push_back(2);
  return axes;
}

// The mesh frame's orientation with its axis `up_axis` along `up` and the next axis (cyclically) along the
// horizontal `h`.
Eigen::Quaterniond resting_on(int up_axis, const Eigen::Vector3d& up, const Eigen::Vector3d& h) {
  Eigen::Matrix3d r;
  r.col(up_axis) = up;
  r.col((up_axis + 1) % 3) = h;
  r.col((up_axis + 2) % 3) = up.cross(h);
  return Eigen::Quaterniond(r).normalized();
}

}  // namespace

MeshPlacement place_mesh(std::shared_ptr<const MeshShape> shape, const OrientedBox& detected, const Plane& floor,
                         const Cloud& points, const Cloud* organized, const Intrinsics* intrinsics) {
  ObjectLikelihoodConfig c;
  c.mesh = shape;
  ObjectLikelihood likelihood(c);
  likelihood.set_frame(points, organized, intrinsics);
  const Eigen::Vector3d up = floor.normal.normalized();
  // A horizontal reference (the detected box's longest axis that is not along the normal), and the cluster's
  // height (the box's edge along the normal).
  const Eigen::Matrix3d axes = detected.pose.orientation.toRotationMatrix();
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3 && ref.norm() < 0.5; ++k) ref = axes.col(k) - axes.col(k).dot(up) * up;
  ref.normalize();
  int vertical = 0;
  for (int k = 1; k < 3; ++k) vertical = std::abs(axes.col(k).dot(up)) > std::abs(axes.col(vertical).dot(up)) ? k : vertical;
  const Eigen::Vector3d centre = shape->mesh->bounds().center();
  MeshPlacement best;
  best.log_likelihood = -1e300;
  for (int up_axis : upright_axes(*shape, detected.size[vertical])) {
    for (int turn = 0; turn < 8; ++turn) {
      Pose candidate;
      candidate.orientation = resting_on(up_axis, up, Eigen::AngleAxisd(turn * M_PI / 4, up) * ref);
      candidate.position = detected.pose.position - candidate.orientation * centre;
      candidate = likelihood.refine(candidate, 10, 0.02);
      const double ll = likelihood.log_likelihood(candidate.isometry().cast<float>());
      if (ll > best.log_likelihood) best = {candidate, ll, likelihood.local_fit(candidate, 0.01, 0.03, 20)};
    }
  }
  return best;
}

}  // namespace mmt::controlled
