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

//! The mesh's principal frame in its own: the origin at the centroid of its volume, the axes the principal axes
//! of that volume — z the one whose second moment is farthest from the other two (a body of revolution's axis),
//! x the larger of the other two — or the mesh's own axes when they are principal already (a centred, aligned
//! mesh: identity). What a shape's symmetry is found about, whatever the mesh's origin and axes.
Pose principal_frame(const TriangleMesh& mesh);
//! The box around the mesh along its principal axes: its centre and axes in the mesh's frame, and its full edges
//! along them. A box-shaped mesh whose axes are turned in its frame (the YCB gelatin box's: its axis-aligned box
//! is 89 x 101 mm, the box itself 94 x 73 mm) is this box; for a centred, aligned mesh it is its bounding box.
struct PrincipalBox {
  Pose pose;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};
PrincipalBox principal_box(const TriangleMesh& mesh);
//! The box that stands for the mesh where a box is needed (contact fusion, the fit's floor band): its principal
//! box when it fills 80 % of it (a box-shaped mesh, however turned in its frame), else its axis-aligned bounding
//! box in its frame (an L bracket's principal box is turned off its arms).
PrincipalBox object_box(const TriangleMesh& mesh);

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
//! The same for a point set: its support points in `max_points` directions (each a hull vertex of the set).
std::vector<Eigen::Vector3d> support_points(const std::vector<Eigen::Vector3d>& points, std::size_t max_points);

//! The twelve triangles of a box of full edges `size_m` centred on the origin.
TriangleMesh box_mesh(const Eigen::Vector3d& size_m);
//! A closed prism centred on the origin, z its axis: `outline` (counter-clockwise, x-y plane) extruded over
//! `height_m`. Fan-triangulated caps, so the outline must be star-shaped about its first vertex.
TriangleMesh prism_mesh(const std::vector<Eigen::Vector2d>& outline, double height_m);
//! A drink can as the five-objects scenario builds it: radius 33 mm, height 115 mm, 48 sides (as the shared can).
TriangleMesh can_mesh();
//! An L bracket lying flat: arms 140 mm along x and 90 mm along y, 35 mm wide, 50 mm tall (as the shared one).
TriangleMesh bracket_mesh();
//! The built-in meshes by name ("can", "bracket"); ConfigError naming the choices otherwise.
TriangleMesh builtin_mesh(const std::string& name);
//! Writes `mesh` as a Wavefront OBJ (metres, faces counter-clockwise from outside), which load_mesh reads back;
//! ConfigError naming the file when it cannot be written.
void write_obj(const TriangleMesh& mesh, const std::string& path);

}  // namespace mmt::controlled
