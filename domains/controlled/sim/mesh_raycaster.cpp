#include "domains/controlled/sim/mesh_raycaster.hpp"

#include <algorithm>
#include <limits>

#include "common/error.hpp"

namespace mmt::controlled {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Slab test: whether the ray enters the box before `t_max`.
bool hits_box(const Eigen::AlignedBox3d& b, const Eigen::Vector3d& o, const Eigen::Vector3d& inv_d, double t_max) {
  double t0 = 0.0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    double a = (b.min()[k] - o[k]) * inv_d[k], c = (b.max()[k] - o[k]) * inv_d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return false;
  }
  return true;
}

// Möller–Trumbore: t of the hit, or +inf.
double hit_triangle(const std::array<Eigen::Vector3d, 3>& t, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d e1 = t[1] - t[0], e2 = t[2] - t[0];
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-15) return kInf;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - t[0];
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return kInf;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return kInf;
  const double hit = e2.dot(q) * inv;
  return hit > 1e-9 ? hit : kInf;
}

}  // namespace

MeshRaycaster::MeshRaycaster(const TriangleMesh& mesh) {
  MMT_THROW_UNLESS(!mesh.faces.empty(), "mesh raycaster: the mesh has no faces");
  for (const auto& f : mesh.faces) {
    triangles_.push_back({mesh.vertices[static_cast<std::size_t>(f[0])], mesh.vertices[static_cast<std::size_t>(f[1])],
                          mesh.vertices[static_cast<std::size_t>(f[2])]});
    centroids_.push_back((triangles_.back()[0] + triangles_.back()[1] + triangles_.back()[2]) / 3.0);
  }
  nodes_.reserve(2 * triangles_.size());
  build(0, static_cast<int>(triangles_.size()));
}

int MeshRaycaster::build(int first, int count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{});
  Eigen::AlignedBox3d box, centres;
  for (int i = first; i < first + count; ++i) {
    for (const auto& v : triangles_[static_cast<std::size_t>(i)]) box.extend(v);
    centres.extend(centroids_[static_cast<std::size_t>(i)]);
  }
  nodes_[static_cast<std::size_t>(index)].box = box;
  if (count <= 4) {
    nodes_[static_cast<std::size_t>(index)].first = first;
    nodes_[static_cast<std::size_t>(index)].count = count;
    return index;
  }
  int axis;
  centres.sizes().maxCoeff(&axis);
  const int mid = first + count / 2;
  // Partition triangles and centroids together around the median centroid along the axis.
  std::vector<int> order(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) order[static_cast<std::size_t>(i)] = first + i;
  std::nth_element(order.begin(), order.begin() + count / 2, order.end(), [&](int a, int b) {
    return centroids_[static_cast<std::size_t>(a)][axis] < centroids_[static_cast<std::size_t>(b)][axis];
  });
  std::vector<std::array<Eigen::Vector3d, 3>> tris;
  std::vector<Eigen::Vector3d> cents;
  for (int i : order) {
    tris.push_back(triangles_[static_cast<std::size_t>(i)]);
    cents.push_back(centroids_[static_cast<std::size_t>(i)]);
  }
  std::copy(tris.begin(), tris.end(), triangles_.begin() + first);
  std::copy(cents.begin(), cents.end(), centroids_.begin() + first);
  const int left = build(first, mid - first);
  const int right = build(mid, first + count - mid);
  nodes_[static_cast<std::size_t>(index)].left = left;
  nodes_[static_cast<std::size_t>(index)].right = right;
  return index;
}

double MeshRaycaster::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  const Eigen::Vector3d inv_d = d.cwiseInverse();
  double best = kInf;
  std::array<int, 128> stack{};
  int top = 0;
  stack[static_cast<std::size_t>(top++)] = 0;
  while (top > 0) {
    const Node& n = nodes_[static_cast<std::size_t>(stack[static_cast<std::size_t>(--top)])];
    if (!hits_box(n.box, o, inv_d, best)) continue;
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i)
        best = std::min(best, hit_triangle(triangles_[static_cast<std::size_t>(i)], o, d));
    } else if (top + 2 <= static_cast<int>(stack.size())) {
      stack[static_cast<std::size_t>(top++)] = n.left;
      stack[static_cast<std::size_t>(top++)] = n.right;
    }
  }
  return best;
}

}  // namespace mmt::controlled
