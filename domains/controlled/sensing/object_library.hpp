#pragma once
// The object library (thesis §4.1): the known objects the controlled domain can detect and track, read once from
// a YAML file (domains/controlled/sensing/objects.yaml by default). Each entry carries what the master's local model needs
// (full box edges in m, mass in kg, Coulomb friction, restitution in [0, 1]) and a model for the tracker: the box
// primitive, or a PCD/PLY/OBJ mesh (path relative to the YAML file) sampled into a model cloud in the box frame
// (centre, x along the longest edge, z along the shortest). Every entry is validated on load; a bad one is a
// ConfigError naming the file, the entry and the field.
#include "domains/controlled/sensing/library_box.hpp"
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "domains/controlled/sensing/frame.hpp"
#include "domains/controlled/sensing/mesh.hpp"

namespace mmt::controlled {

struct ObjectEntry {
  std::string name;
  Eigen::Vector3d dimensions_m = library_box_size_m();  //!< full edges, sorted longest (x) to shortest (z)
  double mass_kg = 0.3;
  double friction = 0.5;       //!< Coulomb coefficient
  double restitution = 0.1;    //!< [0, 1]
  std::filesystem::path mesh;  //!< empty = the box primitive; else an absolute path to a .pcd, .ply or .obj
  //! A mesh object (`--object mesh:FILE`, or a library entry with an .obj/.ply model, see resolve_object): the
  //! object is this mesh, in its own frame — tracked with its distance field, sent as its hull or convex parts
  //! (dimensions_m is then its bounding box, unsorted). Null: a box.
  std::shared_ptr<const TriangleMesh> geometry;
  Symmetry symmetry = Symmetry::Box;  //!< a mesh's: --symmetry's, or the library entry's `symmetry`
  bool symmetry_auto = false;         //!< a mesh's symmetry is what its shape hides (found when it is tracked)
  //! Where a mesh's symmetry lies in its frame: its centre and principal axes (principal_frame), or what the
  //! shape's search found (auto). Identity for a box. The object's pose is always its mesh frame's.
  Pose symmetry_frame;
  std::string library_symmetry = "auto";  //!< the library entry's `symmetry` (auto|none|box|axial)
  //! `--object SPEC@side` (a mesh, --scenario teleop): the remote world lays it on its side, its z axis along the
  //! floor's y (a can then rolls under a push along x). Not the library's: where the object rests in the scene.
  bool on_side = false;
};

class ObjectLibrary {
 public:
  //! Reads and validates `path`; ConfigError naming the entry and field on any bad value.
  static ObjectLibrary load(const std::filesystem::path& path);
  //! The entry called `name`; ConfigError listing the known names when there is none.
  const ObjectEntry& at(const std::string& name) const;
  const std::vector<ObjectEntry>& entries() const { return entries_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::vector<ObjectEntry> entries_;
};

//! The model cloud of `entry` in its box frame, points about `spacing_m` apart on the surface, seeded. A mesh is
//! sampled uniformly by area and moved into the box frame of its PCA bounding box; ConfigError naming the entry
//! when the mesh cannot be read.
Cloud::Ptr sample_model_cloud(const ObjectEntry& entry, double spacing_m, std::uint64_t seed = 1);

//! "box:LxWxH" in metres → full edges sorted longest first (x) to shortest (z); ConfigError naming the fix.
Eigen::Vector3d parse_box_object(const std::string& spec);

//! `--object A,B,...` split into its specs; ConfigError hinting the 'x' when a box's edges were separated by
//! commas (box:0.21,0.09,0.06 reads as the objects "box:0.21", "0.09" and "0.06").
std::vector<std::string> split_object_list(const std::string& list);

//! One object as the command line names it (`--object`, both executables): `box:LxWxH`; `mesh:FILE` (.obj or
//! .ply, loaded and checked now); or the name of an entry of the object library at `library`, whose .obj/.ply
//! model is loaded the same way and tracked and modelled as that mesh (its `dimensions` must be the mesh's
//! bounding box within 5 mm; a .pcd model is a cloud, not a closed surface: the entry stays its box).
//! `symmetry` applies to meshes: "auto" (found from the shape when it is tracked), "none", "box" or "axial"; a
//! library entry's own `symmetry` field is used when `symmetry` is "auto". ConfigError naming the fault.
//! The density a `mesh:FILE` object's mass is its volume at, kg/m³: a packed food box's (the YCB boxes 185 to
//! 710); a can of 330 ml, 0.2 kg. A library entry with a mesh gives its own mass.
constexpr double kMeshDensityKgM3 = 500.0;

ObjectEntry resolve_object(const std::string& spec, const std::filesystem::path& library,
                           const std::string& symmetry = "auto");

}  // namespace mmt::controlled
