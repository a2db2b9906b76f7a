#include "domains/controlled/tracking/distance_field.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "common/error.hpp"

namespace mmt::controlled {

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  // The closest point by Voronoi region of the triangle: a vertex, an edge, or the face.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

DistanceField::DistanceField(const TriangleMesh& mesh, double cell_m, double band_m) : cell_(cell_m) {
  MMT_THROW_UNLESS(cell_m > 0 && band_m > 0, "distance field: cell and band must be > 0");
  MMT_THROW_UNLESS(!mesh.vertices.empty() && !mesh.faces.empty(), "distance field: the mesh is empty");
  const Eigen::AlignedBox3d bounds = mesh.bounds();
  // One cell beyond the band on every side, so the trilinear corners of any point within the band exist.
  const Eigen::Vector3d origin = bounds.min() - Eigen::Vector3d::Constant(band_m + cell_m);
  const Eigen::Vector3d span = bounds.sizes() + Eigen::Vector3d::Constant(2 * (band_m + cell_m));
  const Eigen::Vector3d n = (span / cell_m).array().ceil() + 1.0;
  MMT_THROW_UNLESS(n.prod() <= 64e6, "distance field: over 64 M cells; use a larger cell");
  nx_ = static_cast<std::size_t>(n.x());
  ny_ = static_cast<std::size_t>(n.y());
  nz_ = static_cast<std::size_t>(n.z());
  band_ = static_cast<float>(band_m);
  inv_cell_ = static_cast<float>(1.0 / cell_m);
  ox_ = static_cast<float>(origin.x());
  oy_ = static_cast<float>(origin.y());
  oz_ = static_cast<float>(origin.z());
  max_x_ = static_cast<float>(nx_ - 1);
  max_y_ = static_cast<float>(ny_ - 1);
  max_z_ = static_cast<float>(nz_ - 1);
  d_.assign(nx_ * ny_ * nz_, band_);
  const auto cell_index = [&](double v, double o, std::size_t count) {
    return static_cast<std::size_t>(std::clamp(std::floor((v - o) / cell_m), 0.0, static_cast<double>(count - 1)));
  };
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(f[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(f[2])];
    const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c).array() - band_m;
    const Eigen::Vector3d hi = a.cwiseMax(b).cwiseMax(c).array() + band_m;
    for (std::size_t z = cell_index(lo.z(), origin.z(), nz_); z <= cell_index(hi.z(), origin.z(), nz_) + 1 && z < nz_; ++z)
      for (std::size_t y = cell_index(lo.y(), origin.y(), ny_); y <= cell_index(hi.y(), origin.y(), ny_) + 1 && y < ny_; ++y)
        for (std::size_t x = cell_index(lo.x(), origin.x(), nx_); x <= cell_index(hi.x(), origin.x(), nx_) + 1 && x < nx_; ++x) {
          const Eigen::Vector3d p = origin + cell_m * Eigen::Vector3d(static_cast<double>(x), static_cast<double>(y),
                                                                      static_cast<double>(z));
          float& cell = d_[(z * ny_ + y) * nx_ + x];
          cell = std::min(cell, static_cast<float>(std::min(point_triangle_distance(p, a, b, c), band_m)));
        }
  }
  apply_sign(mesh, origin);
}

void DistanceField::apply_sign(const TriangleMesh& mesh, const Eigen::Vector3d& origin) {
  // For every row of cells along x, where the line crosses the surface; cells after an odd number of crossings are
  // inside. The rows are moved off the grid by a micrometre so that they never run exactly along an edge or
  // through a vertex of axis-aligned geometry (a crossing counted twice would flip the rest of the row).
  const double off = 1.3e-6;
  std::vector<std::vector<double>> crossings(ny_ * nz_);
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(f[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(f[2])];
    const double ylo = std::min({a.y(), b.y(), c.y()}), yhi = std::max({a.y(), b.y(), c.y()});
    const double zlo = std::min({a.z(), b.z(), c.z()}), zhi = std::max({a.z(), b.z(), c.z()});
    const auto first = [&](double lo, double o) { return static_cast<long>(std::ceil((lo - o - off) / cell_)); };
    const auto last = [&](double hi, double o) { return static_cast<long>(std::floor((hi - o - off) / cell_)); };
    const double det = (b.y() - a.y()) * (c.z() - a.z()) - (c.y() - a.y()) * (b.z() - a.z());
    if (std::abs(det) < 1e-18) continue;  // edge-on to the rows: no crossing
    for (long z = std::max(0L, first(zlo, origin.z())); z <= std::min<long>(static_cast<long>(nz_) - 1, last(zhi, origin.z())); ++z)
      for (long y = std::max(0L, first(ylo, origin.y())); y <= std::min<long>(static_cast<long>(ny_) - 1, last(yhi, origin.y())); ++y) {
        const double py = origin.y() + static_cast<double>(y) * cell_ + off, pz = origin.z() + static_cast<double>(z) * cell_ + off;
        // Barycentric coordinates of (py, pz) in the triangle's projection on the y-z plane.
        const double u = ((py - a.y()) * (c.z() - a.z()) - (c.y() - a.y()) * (pz - a.z())) / det;
        const double v = ((b.y() - a.y()) * (pz - a.z()) - (py - a.y()) * (b.z() - a.z())) / det;
        if (u < 0 || v < 0 || u + v > 1) continue;
        crossings[static_cast<std::size_t>(z) * ny_ + static_cast<std::size_t>(y)].push_back(
            a.x() + u * (b.x() - a.x()) + v * (c.x() - a.x()));
      }
  }
  for (std::size_t row = 0; row < crossings.size(); ++row) {
    auto& xs = crossings[row];
    if (xs.empty()) continue;
    std::sort(xs.begin(), xs.end());
    std::size_t k = 0;
    for (std::size_t x = 0; x < nx_; ++x) {
      const double px = origin.x() + static_cast<double>(x) * cell_;
      while (k < xs.size() && xs[k] <= px) ++k;
      if (k % 2 == 1) d_[row * nx_ + x] = -d_[row * nx_ + x];
    }
  }
}

void DistanceField::abs_distances(const float* x, const float* y, const float* z, std::size_t n, float* out) const {
  constexpr std::size_t kN = kMaxBatch;
  alignas(64) float fx[kN], fy[kN], fz[kN];
  alignas(64) std::int32_t index[kN], inside[kN];
  // The highest index whose eight corners exist: a NaN point's cell is garbage, and is clamped to a real one.
  const auto last = static_cast<std::int32_t>(d_.size() - nx_ * ny_ - nx_ - 2);
  const float hi_x = max_x_ - 1e-3f, hi_y = max_y_ - 1e-3f, hi_z = max_z_ - 1e-3f;
  const auto sx = static_cast<std::int32_t>(nx_), sxy = static_cast<std::int32_t>(nx_ * ny_);
  for (std::size_t k = 0; k < n; ++k) {  // branch-free: min/max as (a + b ± |a − b|)/2 (see the likelihood)
    const float gx = (x[k] - ox_) * inv_cell_, gy = (y[k] - oy_) * inv_cell_, gz = (z[k] - oz_) * inv_cell_;
    inside[k] = (gx >= 0.0f) & (gy >= 0.0f) & (gz >= 0.0f) & (gx < max_x_) & (gy < max_y_) & (gz < max_z_);
    // Clamped into the grid so the corners exist; outside points are blended to band() below.
    const float cx = 0.5f * (hi_x + 0.5f * (gx + std::abs(gx)) - std::abs(hi_x - 0.5f * (gx + std::abs(gx))));
    const float cy = 0.5f * (hi_y + 0.5f * (gy + std::abs(gy)) - std::abs(hi_y - 0.5f * (gy + std::abs(gy))));
    const float cz = 0.5f * (hi_z + 0.5f * (gz + std::abs(gz)) - std::abs(hi_z - 0.5f * (gz + std::abs(gz))));
    const auto ix = static_cast<std::int32_t>(cx), iy = static_cast<std::int32_t>(cy), iz = static_cast<std::int32_t>(cz);
    fx[k] = cx - static_cast<float>(ix);
    fy[k] = cy - static_cast<float>(iy);
    fz[k] = cz - static_cast<float>(iz);
    index[k] = std::clamp(iz * sxy + iy * sx + ix, 0, last);
  }
  alignas(64) float c[8][kN];
  const auto band_bits = std::bit_cast<std::int32_t>(band_);
  const std::size_t sy = nx_, sz = nx_ * ny_;
  for (std::size_t k = 0; k < n; ++k) {  // the gather: eight loads from four rows
    const float* p = d_.data() + index[k];
    c[0][k] = p[0], c[1][k] = p[1], c[2][k] = p[sy], c[3][k] = p[sy + 1];
    c[4][k] = p[sz], c[5][k] = p[sz + 1], c[6][k] = p[sz + sy], c[7][k] = p[sz + sy + 1];
  }
  for (std::size_t k = 0; k < n; ++k) {
    const float c00 = c[0][k] + fx[k] * (c[1][k] - c[0][k]), c10 = c[2][k] + fx[k] * (c[3][k] - c[2][k]);
    const float c01 = c[4][k] + fx[k] * (c[5][k] - c[4][k]), c11 = c[6][k] + fx[k] * (c[7][k] - c[6][k]);
    const float c0 = c00 + fy[k] * (c10 - c00), c1 = c01 + fy[k] * (c11 - c01);
    const float d = c0 + fz[k] * (c1 - c0);
    // band() outside, also for a NaN point (its comparisons all fail): a bitwise select, which vectorises where
    // the conditional does not.
    const std::int32_t keep = -inside[k];
    out[k] = std::bit_cast<float>((std::bit_cast<std::int32_t>(std::abs(d)) & keep) | (band_bits & ~keep));
  }
}

float DistanceField::signed_distance(const Eigen::Vector3f& p, Eigen::Vector3f& gradient) const {
  const float gx = (p.x() - ox_) * inv_cell_, gy = (p.y() - oy_) * inv_cell_, gz = (p.z() - oz_) * inv_cell_;
  if (!(gx >= 0.0f && gy >= 0.0f && gz >= 0.0f && gx < max_x_ && gy < max_y_ && gz < max_z_)) {
    gradient.setZero();
    return band_;
  }
  const int ix = static_cast<int>(gx), iy = static_cast<int>(gy), iz = static_cast<int>(gz);
  const float fx = gx - static_cast<float>(ix), fy = gy - static_cast<float>(iy), fz = gz - static_cast<float>(iz);
  const float* c = d_.data() + (static_cast<std::size_t>(iz) * ny_ + static_cast<std::size_t>(iy)) * nx_ +
                   static_cast<std::size_t>(ix);
  const std::size_t sy = nx_, sz = nx_ * ny_;
  const float c000 = c[0], c100 = c[1], c010 = c[sy], c110 = c[sy + 1];
  const float c001 = c[sz], c101 = c[sz + 1], c011 = c[sz + sy], c111 = c[sz + sy + 1];
  const float c00 = c000 + fx * (c100 - c000), c10 = c010 + fx * (c110 - c010);
  const float c01 = c001 + fx * (c101 - c001), c11 = c011 + fx * (c111 - c011);
  const float c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  // Derivatives of the interpolant along each axis, per cell, then per metre.
  const float dx0 = (c100 - c000) + fy * ((c110 - c010) - (c100 - c000));
  const float dx1 = (c101 - c001) + fy * ((c111 - c011) - (c101 - c001));
  gradient.x() = (dx0 + fz * (dx1 - dx0)) * inv_cell_;
  gradient.y() = ((c10 - c00) + fz * ((c11 - c01) - (c10 - c00))) * inv_cell_;
  gradient.z() = (c1 - c0) * inv_cell_;
  return c0 + fz * (c1 - c0);
}

}  // namespace mmt::controlled
