#pragma once
// Exact ray casting against a triangle mesh for the synthetic camera: a bounding-volume hierarchy (median split
// along the longest axis, four triangles a leaf) over the mesh in its own frame, Möller–Trumbore per triangle.
// Built once; intersect() is const, allocation-free and safe from any number of threads.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {

class MeshRaycaster {
 public:
  explicit MeshRaycaster(const TriangleMesh& mesh);
  //! Ray parameter t > 0 of the first hit of o + t·d (object frame, d need not be unit), or +inf.
  double intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  const Eigen::AlignedBox3d& bounds() const { return nodes_.front().box; }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int first = 0, count = 0;  // a leaf: triangles [first, first + count); else count = 0 and children below
    int left = -1, right = -1;
  };
  int build(int first, int count);

  std::vector<std::array<Eigen::Vector3d, 3>> triangles_;
  std::vector<Eigen::Vector3d> centroids_;
  std::vector<Node> nodes_;
};

}  // namespace mmt::controlled
