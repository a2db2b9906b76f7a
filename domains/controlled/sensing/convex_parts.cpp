#include "domains/controlled/sensing/convex_parts.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "common/error.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wcast-align"
#include <LinearMath/btConvexHullComputer.h>
#pragma GCC diagnostic pop

namespace mmt::controlled {
namespace {

// A convex hull as its outward face planes n·x <= d, and its volume; no planes for a flat or tiny set.
struct Hull {
  std::vector<Eigen::Vector4d> planes;  // (n, d), n unit
  double volume = 0.0;
  bool contains(const Eigen::Vector3d& p, double tol) const {
    return std::all_of(planes.begin(), planes.end(),
                       [&](const Eigen::Vector4d& f) { return f.head<3>().dot(p) <= f.w() + tol; });
  }
};

Hull hull_of(const std::vector<Eigen::Vector3d>& points) {
  Hull h;
  if (points.size() < 4) return h;
  btConvexHullComputer c;  // Bullet's exact integer hull (Bullet is double precision here, as in sim/)
  if (c.compute(points.front().data(), static_cast<int>(sizeof(Eigen::Vector3d)), static_cast<int>(points.size()),
                0.0, 0.0) < 0.0 ||
      c.faces.size() < 4)
    return h;
  const auto vertex = [&](int i) { return Eigen::Vector3d(c.vertices[i].x(), c.vertices[i].y(), c.vertices[i].z()); };
  for (int f = 0; f < c.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &c.edges[c.faces[f]];
    const Eigen::Vector3d a = vertex(first->getSourceVertex());
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();  // twice the area along the outward normal
    const btConvexHullComputer::Edge* e = first;
    do {
      const Eigen::Vector3d p = vertex(e->getSourceVertex()), q = vertex(e->getTargetVertex());
      h.volume += a.dot(p.cross(q)) / 6.0;  // the face fanned from a: counter-clockwise seen from outside
      newell += p.cross(q);
      e = e->getNextEdgeOfFace();
    } while (e != first);
    if (newell.norm() > 1e-15) {
      const Eigen::Vector3d n = newell.normalized();
      h.planes.emplace_back(n.x(), n.y(), n.z(), n.dot(a));
    }
  }
  if (!(h.volume > 1e-15)) h = {};
  return h;
}

// The mesh's inside on a grid of cell centres, by the parity of crossings along each x row.
struct Grid {
  Eigen::Vector3d origin;
  double cell = 0;
  std::array<int, 3> n{};
  std::vector<std::uint8_t> inside;
  std::size_t at(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(n[1]) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(n[0]) + static_cast<std::size_t>(x);
  }
  Eigen::Vector3d centre(int x, int y, int z) const { return origin + cell * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5); }
  std::array<int, 3> cell_of(const Eigen::Vector3d& p) const {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>(std::floor((p[k] - origin[k]) / cell)), 0, n[k] - 1);
    return c;
  }
};

Grid voxelise(const TriangleMesh& mesh) {
  const Eigen::AlignedBox3d b = mesh.bounds();
  Grid g;
  g.cell = b.sizes().maxCoeff() / kVoxelsAcross;
  g.origin = b.min();
  for (int k = 0; k < 3; ++k) g.n[k] = std::max(1, static_cast<int>(std::ceil(b.sizes()[k] / g.cell)));
  g.inside.assign(static_cast<std::size_t>(g.n[0]) * static_cast<std::size_t>(g.n[1]) * static_cast<std::size_t>(g.n[2]), 0);
  // Rows a hair off the cell centres: a row through an edge or a vertex would count its crossing twice.
  const double off = 0.5 + 1.234567e-4;
  std::vector<std::vector<double>> crossings(static_cast<std::size_t>(g.n[1]) * static_cast<std::size_t>(g.n[2]));
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d& p = mesh.vertices[static_cast<std::size_t>(f[1])];
    const Eigen::Vector3d& q = mesh.vertices[static_cast<std::size_t>(f[2])];
    const double det = (p.y() - a.y()) * (q.z() - a.z()) - (q.y() - a.y()) * (p.z() - a.z());
    if (std::abs(det) < 1e-18) continue;  // edge-on to the rows
    const auto lo = [&](double v, int k) { return std::max(0, static_cast<int>(std::floor((v - g.origin[k]) / g.cell - off)) + 1); };
    const auto hi = [&](double v, int k) { return std::min(g.n[k] - 1, static_cast<int>(std::floor((v - g.origin[k]) / g.cell - off))); };
    for (int z = lo(std::min({a.z(), p.z(), q.z()}), 2); z <= hi(std::max({a.z(), p.z(), q.z()}), 2); ++z)
      for (int y = lo(std::min({a.y(), p.y(), q.y()}), 1); y <= hi(std::max({a.y(), p.y(), q.y()}), 1); ++y) {
        const double py = g.origin.y() + (y + off) * g.cell, pz = g.origin.z() + (z + off) * g.cell;
        const double u = ((py - a.y()) * (q.z() - a.z()) - (q.y() - a.y()) * (pz - a.z())) / det;
        const double v = ((p.y() - a.y()) * (pz - a.z()) - (py - a.y()) * (p.z() - a.z())) / det;
        if (u < 0 || v < 0 || u + v > 1) continue;
        crossings[static_cast<std::size_t>(z) * static_cast<std::size_t>(g.n[1]) + static_cast<std::size_t>(y)]
            .push_back(a.x() + u * (p.x() - a.x()) + v * (q.x() - a.x()));
      }
  }
  for (int z = 0; z < g.n[2]; ++z)
    for (int y = 0; y < g.n[1]; ++y) {
      auto& xs = crossings[static_cast<std::size_t>(z) * static_cast<std::size_t>(g.n[1]) + static_cast<std::size_t>(y)];
      std::sort(xs.begin(), xs.end());
      std::size_t k = 0;
      for (int x = 0; x < g.n[0]; ++x) {
        while (k < xs.size() && xs[k] <= g.origin.x() + (x + 0.5) * g.cell) ++k;
        g.inside[g.at(x, y, z)] = k % 2;
      }
    }
  return g;
}

// A box of cells [lo, hi), part of a partition of the grid, with what is inside it.
struct Region {
  std::array<int, 3> lo{}, hi{};
  std::size_t voxels = 0;
  std::size_t hull_cells = 0;  // cells of the region's tight box whose centres lie in the hull of its voxels
  bool done = false;
  double fill() const { return hull_cells > 0 ? static_cast<double>(voxels) / static_cast<double>(hull_cells) : 1.0; }
};

template <typename F>
void each_cell(const Region& r, F&& f) {
  for (int z = r.lo[2]; z < r.hi[2]; ++z)
    for (int y = r.lo[1]; y < r.hi[1]; ++y)
      for (int x = r.lo[0]; x < r.hi[0]; ++x) f(x, y, z);
}

void measure(const Grid& g, Region& r) {
  std::vector<Eigen::Vector3d> centres;
  Eigen::AlignedBox3d tight;
  each_cell(r, [&](int x, int y, int z) {
    if (g.inside[g.at(x, y, z)]) centres.push_back(g.centre(x, y, z)), tight.extend(centres.back());
  });
  r.voxels = centres.size();
  const Hull h = hull_of(centres);
  r.hull_cells = r.voxels;
  if (h.planes.empty()) return;  // flat: nothing to gain by splitting it
  r.hull_cells = 0;
  each_cell(r, [&](int x, int y, int z) {
    const Eigen::Vector3d c = g.centre(x, y, z);
    r.hull_cells += tight.contains(c) && h.contains(c, 1e-9 * g.cell);
  });
}

// The cut (axis, index) leaving the least bounding-box volume around the voxels on its two sides; axis -1: none.
std::pair<int, int> best_cut(const Grid& g, const Region& r) {
  std::pair<int, int> best{-1, 0};
  double best_volume = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3, n = r.hi[axis] - r.lo[axis];
    // Per slab along the axis: the extent of its voxels in the other two axes.
    std::vector<std::array<int, 4>> slab(static_cast<std::size_t>(n), {INT32_MAX, INT32_MIN, INT32_MAX, INT32_MIN});
    each_cell(r, [&](int x, int y, int z) {
      if (!g.inside[g.at(x, y, z)]) return;
      const std::array<int, 3> c{x, y, z};
      auto& s = slab[static_cast<std::size_t>(c[axis] - r.lo[axis])];
      s = {std::min(s[0], c[a1]), std::max(s[1], c[a1]), std::min(s[2], c[a2]), std::max(s[3], c[a2])};
    });
    // Box volume (in cells) of the voxels in slabs [from, to).
    const auto volume = [&](int from, int to) {
      std::array<int, 4> u{INT32_MAX, INT32_MIN, INT32_MAX, INT32_MIN};
      int first = -1, last = -1;
      for (int i = from; i < to; ++i) {
        const auto& s = slab[static_cast<std::size_t>(i)];
        if (s[0] > s[1]) continue;
        if (first < 0) first = i;
        last = i;
        u = {std::min(u[0], s[0]), std::max(u[1], s[1]), std::min(u[2], s[2]), std::max(u[3], s[3])};
      }
      return first < 0 ? -1.0 : double(last - first + 1) * (u[1] - u[0] + 1) * (u[3] - u[2] + 1);
    };
    for (int k = 1; k < n; ++k) {
      const double left = volume(0, k), right = volume(k, n);
      if (left < 0 || right < 0) continue;  // one side empty: no cut
      if (left + right < best_volume - 1e-9) best_volume = left + right, best = {axis, r.lo[axis] + k};
    }
  }
  return best;
}

// Surface points with outward normals: the mesh's vertices (normals summed over their faces) and samples.
SurfaceSamples surface_points(const TriangleMesh& mesh, double spacing) {
  SurfaceSamples s = sample_mesh_surface(mesh, spacing, 11);
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& f : mesh.faces) {
    const auto& v = mesh.vertices;
    const Eigen::Vector3d n = (v[static_cast<std::size_t>(f[1])] - v[static_cast<std::size_t>(f[0])])
                                  .cross(v[static_cast<std::size_t>(f[2])] - v[static_cast<std::size_t>(f[0])]);
    for (int k : f) normals[static_cast<std::size_t>(k)] += n;
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    s.points.push_back(mesh.vertices[i]);
    s.normals.push_back(normals[i].normalized());
  }
  return s;
}

// A region's part: the surface points in it, and its inside on its cut faces. A point belongs to the region its
// solid side is in (nudged inwards along its normal): a wall lying on a cut goes with the solid behind it.
std::vector<Eigen::Vector3d> part_points(const Grid& g, const Region& r, const SurfaceSamples& surface) {
  std::vector<Eigen::Vector3d> out;
  const auto in_region = [&](const Eigen::Vector3d& p) {
    const auto c = g.cell_of(p);
    for (int k = 0; k < 3; ++k)
      if (c[k] < r.lo[k] || c[k] >= r.hi[k]) return false;
    return true;
  };
  for (std::size_t i = 0; i < surface.points.size(); ++i)
    if (in_region(surface.points[i] - 1e-3 * g.cell * surface.normals[i])) out.push_back(surface.points[i]);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int face = side == 0 ? r.lo[axis] : r.hi[axis];
      if (face == 0 || face == g.n[axis]) continue;  // the grid's own boundary: no cut there
      Region layer = r;  // the cells along the cut
      layer.lo[axis] = side == 0 ? face : face - 1;
      layer.hi[axis] = layer.lo[axis] + 1;
      const double plane = g.origin[axis] + face * g.cell;
      each_cell(layer, [&](int x, int y, int z) {  // the inside along the cut, onto the cut plane
        if (!g.inside[g.at(x, y, z)]) return;
        Eigen::Vector3d c = g.centre(x, y, z);
        c[axis] = plane;
        out.push_back(c);
      });
      // Where the surface crosses the cut: points of either side within half a cell of it, onto the plane (exact
      // for a surface square to the cut), so the part's edge along the cut is the surface's, not a voxel's.
      for (std::size_t i = 0; i < surface.points.size(); ++i) {
        const Eigen::Vector3d& p = surface.points[i];
        // A wall lying along the cut is not crossing it (it went with its solid side above).
        if (std::abs(p[axis] - plane) > 0.5 * g.cell || std::abs(surface.normals[i][axis]) > 0.7) continue;
        Eigen::Vector3d q = p;
        q[axis] = plane;
        // Only where this side is solid along the cut (the cell behind the point, on this side of the plane).
        auto c = g.cell_of(q - 1e-3 * g.cell * surface.normals[i]);
        c[axis] = layer.lo[axis];
        bool on_face = true;
        for (int k = 0; k < 3; ++k)
          if (k != axis && (c[k] < r.lo[k] || c[k] >= r.hi[k])) on_face = false;
        if (on_face && g.inside[g.at(c[0], c[1], c[2])]) out.push_back(q);
      }
    }
  return out;
}

}  // namespace

double hull_volume(const std::vector<Eigen::Vector3d>& points) { return hull_of(points).volume; }

ConvexParts convex_parts(const TriangleMesh& mesh, std::size_t max_points, std::size_t max_parts) {
  MMT_THROW_UNLESS(max_parts >= 1 && max_points >= 4 * max_parts, "convex_parts: at least 4 points per part");
  ConvexParts out;
  const std::vector<Eigen::Vector3d> hull = hull_points(mesh, max_points);
  const double hull_v = hull_volume(hull);
  out.fill = hull_v > 0.0 ? std::clamp(mesh.volume() / hull_v, 0.0, 1.0) : 1.0;
  out.parts.push_back(hull);
  if (out.fill >= kConvexFill || max_parts == 1) return out;

  const Grid g = voxelise(mesh);
  std::vector<Region> regions(1);
  regions[0].hi = g.n;
  measure(g, regions[0]);
  while (regions.size() < max_parts) {  // split the region with the most concave volume first
    Region* worst = nullptr;
    for (auto& r : regions)
      if (!r.done && r.fill() < kPartFill && (!worst || r.hull_cells - r.voxels > worst->hull_cells - worst->voxels))
        worst = &r;
    if (!worst) break;
    const auto [axis, at] = best_cut(g, *worst);
    if (axis < 0) {
      worst->done = true;
      continue;
    }
    Region right = *worst;
    worst->hi[axis] = right.lo[axis] = at;
    measure(g, *worst);
    measure(g, right);
    regions.push_back(right);
  }
  if (regions.size() == 1) return out;  // nothing to split: the hull
  const SurfaceSamples surface = surface_points(mesh, 0.5 * g.cell);
  std::vector<std::vector<Eigen::Vector3d>> parts;
  const std::size_t budget = max_points / regions.size();
  for (const Region& r : regions) {
    auto points = part_points(g, r, surface);
    if (hull_volume(points) <= 0.0) continue;  // a sliver: its neighbours' parts cover it
    parts.push_back(points.size() > budget ? support_points(points, budget) : points);
  }
  if (parts.size() >= 2) out.parts = std::move(parts);
  return out;
}

}  // namespace mmt::controlled
