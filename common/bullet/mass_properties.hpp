#pragma once
// Mass properties of a rigid body of uniform density, for the two Bullet worlds (the master's local model and the
// controlled side's remote world), so that a body turns and tips alike in both: a box's, and a union of convex
// hulls' (a hull or a compound of convex parts). Header-only: it includes Bullet, so only those two libraries'
// sources include it (each links Bullet privately, in double precision).
// Units: metres, the object's own frame; inertia per kilogram, m².
#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "common/bullet/convert.hpp"

namespace mmt::bullet {

// Where the mass is: the principal frame (centre of mass, principal axes) in the object frame, and the principal
// moments of inertia per kilogram, for a uniform density.
struct MassProperties {
  Pose principal;
  Eigen::Vector3d inertia_per_kg = Eigen::Vector3d::Ones();
};

inline MassProperties box_mass_properties(const Eigen::Vector3d& size) {
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  return {Pose{}, Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()) / 12.0};
}

// Volume and second moment ∫ x xᵀ dV of each part's convex hull (its faces fanned into tetrahedra from an inner
// point), summed: a compound is the union of its parts.
inline MassProperties hull_mass_properties(const std::vector<std::vector<Eigen::Vector3d>>& hulls) {
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& points : hulls) {
    btConvexHullComputer hull;
    hull.compute(points.front().data(), static_cast<int>(sizeof(Eigen::Vector3d)), static_cast<int>(points.size()),
                 0.0, 0.0);
    Eigen::Vector3d inner = Eigen::Vector3d::Zero();
    for (int i = 0; i < hull.vertices.size(); ++i) inner += from_bt(hull.vertices[i]);
    inner /= std::max(1, hull.vertices.size());
    for (int f = 0; f < hull.faces.size(); ++f) {
      const btConvexHullComputer::Edge* e0 = &hull.edges[hull.faces[f]];
      const Eigen::Vector3d a = from_bt(hull.vertices[e0->getSourceVertex()]);
      for (const btConvexHullComputer::Edge* e = e0->getNextEdgeOfFace(); e->getTargetVertex() != e0->getSourceVertex();
           e = e->getNextEdgeOfFace()) {
        const Eigen::Vector3d b = from_bt(hull.vertices[e->getSourceVertex()]);
        const Eigen::Vector3d c = from_bt(hull.vertices[e->getTargetVertex()]);
        const double v = std::abs((a - inner).dot((b - inner).cross(c - inner))) / 6.0;
        const Eigen::Vector3d sum = inner + a + b + c;
        Eigen::Matrix3d outer = sum * sum.transpose();
        outer += inner * inner.transpose() + a * a.transpose() + b * b.transpose() + c * c.transpose();
        volume += v;
        first += v * sum / 4.0;
        second += v / 20.0 * outer;
      }
    }
  }
  MassProperties mp;
  if (!(volume > 0.0)) return mp;  // flat hulls: the callers refuse them; keep the identity frame
  const Eigen::Vector3d com = first / volume;
  const Eigen::Matrix3d central = second / volume - com * com.transpose();  // per unit mass, about the com
  const Eigen::Matrix3d inertia = central.trace() * Eigen::Matrix3d::Identity() - central;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
  Eigen::Matrix3d axes = eig.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  mp.principal.position = com;
  mp.principal.orientation = Eigen::Quaterniond(axes).normalized();
  mp.inertia_per_kg = eig.eigenvalues().cwiseMax(1e-12);
  return mp;
}

}  // namespace mmt::bullet
