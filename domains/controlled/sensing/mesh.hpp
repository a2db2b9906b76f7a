#pragma once
// Rigid objects given by a triangle mesh: Wavefront OBJ or PLY, metres, in the object's own frame. Read with assimp
// (polygons triangulated), then welded by position — textured meshes such as the YCB ones repeat a vertex wherever
// its texture coordinates change, which would otherwise open every seam; faces the weld collapses are dropped — and
// validated: closed (each edge met again, reversed, by another face), no degenerate face, faces pointing out, an
// extent between 1 cm and 1 m. A mesh that fails is a ConfigError naming
// the file and the fault (the executables exit 2).
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/geometry.hpp"  // Symmetry

namespace mmt::controlled {


struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;  //!< m, object frame
  std::vector<std::array<int, 3>> faces;  //!< indices into vertices, counter-clockwise seen from outside

  Eigen::AlignedBox3d bounds() const;
  double area() const;    //!< m²
  double volume() const;  //!< m³, by the divergence theorem: positive when the faces point outwards
  Eigen::Vector3d face_normal(std::size_t face) const;  //!< unit, outward
};

//! Loads `path` (.obj or .ply) and validates it (validate_mesh); ConfigError naming the file and the fault.
TriangleMesh load_mesh(const std::filesystem::path& path);

//! The first fault of `mesh` in words ("3 edges are open (…)", "face 12 is degenerate", "it spans 4 mm"), or empty.
std::string mesh_fault(const TriangleMesh& mesh);

//! Points spread uniformly by area over the surface, about `spacing_m` apart, each with its face's outward normal.
struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points, normals;
};
SurfaceSamples sample_mesh_surface(const TriangleMesh& mesh, double spacing_m, std::uint64_t seed = 1);

//! Vertices of the mesh's convex hull, at most `max_points` (the IDL's bound): the support points of the mesh in
//! `max_points` directions spread evenly over the sphere, duplicates removed. Every point returned is a hull
//! vertex; with fewer hull vertices than directions the hull is complete.
std::vector<Eigen::Vector3d> hull_points(const TriangleMesh& mesh, std::size_t max_points);

//! The twelve triangles of a box of full edges `size_m` centred on the origin.
TriangleMesh box_mesh(const Eigen::Vector3d& size_m);

}  // namespace mmt::controlled
