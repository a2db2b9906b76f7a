#pragma once
// Signed distance to a closed mesh's surface (negative inside), precomputed once on a regular grid around the mesh
// (object frame) and read with trilinear interpolation: the likelihood's distance for any rigid object, as the
// closed form is for a box. Exact (to the interpolation) within `band_m` of the surface — the likelihood clamps
// distances there anyway — and ±`band_m` beyond it; outside the grid `band_m`. The magnitude is built per triangle
// over the cells of its bounding box grown by the band, so the cost follows the surface, not the volume; the sign
// from the parity of crossings along each grid row (exact for a closed mesh). Signed, because the Gauss–Newton
// refinement needs a gradient that does not vanish on the surface, as an unsigned one's does.
// Reads never allocate; the field is immutable once built, so trackers share one.
#include <Eigen/Core>
#include <vector>

#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {

class DistanceField {
 public:
  //! ConfigError when the cell or band is not positive, or the grid would exceed 64 M cells.
  DistanceField(const TriangleMesh& mesh, double cell_m, double band_m);

  //! Trilinear signed distance at a point of the object frame (m, negative inside); band() outside the grid.
  float signed_distance(float x, float y, float z) const {
    const float gx = (x - ox_) * inv_cell_, gy = (y - oy_) * inv_cell_, gz = (z - oz_) * inv_cell_;
    if (!(gx >= 0.0f && gy >= 0.0f && gz >= 0.0f && gx < max_x_ && gy < max_y_ && gz < max_z_)) return band_;
    const int ix = static_cast<int>(gx), iy = static_cast<int>(gy), iz = static_cast<int>(gz);
    const float fx = gx - static_cast<float>(ix), fy = gy - static_cast<float>(iy), fz = gz - static_cast<float>(iz);
    const float* c = d_.data() + (static_cast<std::size_t>(iz) * ny_ + static_cast<std::size_t>(iy)) * nx_ +
                     static_cast<std::size_t>(ix);
    const std::size_t sy = nx_, sz = nx_ * ny_;
    const float c00 = c[0] + fx * (c[1] - c[0]), c10 = c[sy] + fx * (c[sy + 1] - c[sy]);
    const float c01 = c[sz] + fx * (c[sz + 1] - c[sz]), c11 = c[sz + sy] + fx * (c[sz + sy + 1] - c[sz + sy]);
    const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
  }
  //! |signed distance| of n points at once (object frame, structure of arrays), as signed_distance() reads them:
  //! band() outside the grid. The likelihood's hot loop: cell and weights are computed branch-free for the
  //! block (vectorised), then the eight corners gathered, then blended (vectorised). n <= kMaxBatch.
  static constexpr std::size_t kMaxBatch = 64;
  void abs_distances(const float* x, const float* y, const float* z, std::size_t n, float* out) const;
  //! The signed distance and its gradient (the trilinear interpolant's own, from the same eight corners), object
  //! frame; the gradient is zero outside the grid.
  float signed_distance(const Eigen::Vector3f& p, Eigen::Vector3f& gradient) const;

  float band() const { return band_; }
  double cell_m() const { return cell_; }
  Eigen::Vector3i cells() const { return {static_cast<int>(nx_), static_cast<int>(ny_), static_cast<int>(nz_)}; }

 private:
  void apply_sign(const TriangleMesh& mesh, const Eigen::Vector3d& origin);

  double cell_;
  float band_, inv_cell_, ox_, oy_, oz_, max_x_, max_y_, max_z_;
  std::size_t nx_, ny_, nz_;
  std::vector<float> d_;  // x fastest, then y, then z
};

//! Exact distance from `p` to the triangle (a, b, c) (Ericson, Real-Time Collision Detection §5.1.5).
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

}  // namespace mmt::controlled
