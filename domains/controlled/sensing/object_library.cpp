#include "domains/controlled/sensing/object_library.hpp"

#include "domains/controlled/sensing/mesh.hpp"

#include <functional>

#include <cstdlib>

#include <array>

#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <random>
#include <set>

#include "common/cli.hpp"
#include "common/error.hpp"
#include "domains/controlled/sensing/detection.hpp"

namespace mmt::controlled {
namespace {

namespace fs = std::filesystem;

double number(const YAML::Node& n, const std::string& where, const char* field, double lo, double hi) {
  const YAML::Node v = n[field];
  if (!v) throw ConfigError(where + ": missing '" + std::string(field) + "'");
  double x = 0;
  try {
    x = v.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where + ": '" + std::string(field) + "' must be a number");
  }
  if (!(x >= lo && x <= hi))
    throw ConfigError(where + ": '" + std::string(field) + "' = " + std::to_string(x) + " is outside [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

using Triangles = std::vector<std::array<Eigen::Vector3d, 3>>;

// An OBJ or PLY mesh through assimp (mesh.hpp), validated there; its triangles as corner triples.
Triangles read_mesh(const fs::path& path, const std::string& where) {
  TriangleMesh mesh;
  try {
    mesh = load_mesh(path);
  } catch (const ConfigError& e) {
    throw ConfigError(where + ": 'model' " + e.what());
  }
  Triangles tris;
  for (const auto& f : mesh.faces)
    tris.push_back({mesh.vertices[static_cast<std::size_t>(f[0])], mesh.vertices[static_cast<std::size_t>(f[1])],
                    mesh.vertices[static_cast<std::size_t>(f[2])]});
  return tris;
}

Cloud::Ptr sample_triangles(const Triangles& tris, double spacing,
                            std::uint64_t seed) {
  std::vector<double> cumulative;
  double area = 0;
  for (const auto& t : tris) cumulative.push_back(area += 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm());
  auto out = std::make_shared<Cloud>();
  if (area <= 0) return out;
  const auto n = static_cast<std::size_t>(std::clamp(area / (spacing * spacing), 100.0, 200000.0));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * area) -
                                            cumulative.begin());
    const auto& t = tris[std::min(k, tris.size() - 1)];
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;  // fold the square onto the triangle: uniform by area
    const Eigen::Vector3d p = t[0] + a * (t[1] - t[0]) + b * (t[2] - t[0]);
    out->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  return out;
}

Triangles box_triangles(const Eigen::Vector3d& size) {
  const Eigen::Vector3d h = 0.5 * size;
  Triangles tris;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      std::array<Eigen::Vector3d, 4> q;
      for (int k = 0; k < 4; ++k) {
        q[static_cast<std::size_t>(k)][axis] = side * h[axis];
        q[static_cast<std::size_t>(k)][a] = (k == 1 || k == 2 ? 1 : -1) * h[a];
        q[static_cast<std::size_t>(k)][b] = (k >= 2 ? 1 : -1) * h[b];
      }
      tris.push_back({q[0], q[1], q[2]});
      tris.push_back({q[0], q[2], q[3]});
    }
  return tris;
}

}  // namespace

ObjectLibrary ObjectLibrary::load(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ConfigError("object library " + path.string() + " does not exist");
  if (!fs::is_regular_file(path, ec))  // a directory read as YAML is a raw libstdc++ error
    throw ConfigError("object library " + path.string() + " is " +
                      (fs::is_directory(path, ec) ? "a directory" : "not a regular file") +
                      ": give the YAML file itself, e.g. domains/controlled/sensing/objects.yaml");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw ConfigError("object library " + path.string() + ": " + e.what());
  }
  // A scalar or sequence root has no keys (operator[] would throw YAML::BadSubscript; found by fuzz_object_library).
  if (!root.IsMap()) throw ConfigError("object library " + path.string() + ": needs a non-empty 'objects' list");
  const YAML::Node list = root["objects"];
  if (!list || !list.IsSequence() || list.size() == 0)
    throw ConfigError("object library " + path.string() + ": needs a non-empty 'objects' list");
  ObjectLibrary lib;
  lib.path_ = path;
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    std::string where = "object library " + path.string() + ", entry " + std::to_string(i + 1);
    ObjectEntry e;
    if (!n.IsMap() || !n["name"] || !n["name"].IsScalar() || n["name"].as<std::string>().empty())
      throw ConfigError(where + ": missing 'name'");
    e.name = n["name"].as<std::string>();
    where += " ('" + e.name + "')";
    if (e.name.rfind("box:", 0) == 0 || !names.insert(e.name).second)
      throw ConfigError(where + ": 'name' must be unique and not start with 'box:'");
    const YAML::Node dims = n["dimensions"];
    if (!dims || !dims.IsSequence() || dims.size() != 3)
      throw ConfigError(where + ": 'dimensions' must be three edge lengths in metres");
    std::array<double, 3> d{};
    for (std::size_t k = 0; k < 3; ++k) {
      try {
        d[k] = dims[k].as<double>();
      } catch (const YAML::Exception&) {
        throw ConfigError(where + ": 'dimensions' must be three edge lengths in metres");
      }
      if (!(d[k] > 0.005 && d[k] < 2.0)) throw ConfigError(where + ": 'dimensions' must be in (0.005, 2) m");
    }
    std::sort(d.begin(), d.end(), std::greater<>());
    e.dimensions_m = Eigen::Vector3d(d[0], d[1], d[2]);
    e.mass_kg = number(n, where, "mass", 1e-3, 100.0);
    e.friction = number(n, where, "friction", 0.0, 5.0);
    e.restitution = number(n, where, "restitution", 0.0, 1.0);
    e.library_symmetry = "auto";
    if (const YAML::Node sym = n["symmetry"]) {
      e.library_symmetry = sym.IsScalar() ? sym.as<std::string>() : "";
      if (e.library_symmetry != "auto" && e.library_symmetry != "none" && e.library_symmetry != "box" &&
          e.library_symmetry != "axial")
        throw ConfigError(where + ": 'symmetry' must be auto, none, box or axial");
    }
    const YAML::Node model = n["model"];
    if (!model) throw ConfigError(where + ": missing 'model' (box, or {mesh: PATH})");
    if (model.IsScalar() && model.as<std::string>() == "box") {
      // the primitive: nothing more to read
    } else if (model.IsMap() && model["mesh"] && model["mesh"].IsScalar()) {
      e.mesh = fs::path(model["mesh"].as<std::string>());
      if (e.mesh.is_relative()) e.mesh = path.parent_path() / e.mesh;
      const std::string ext = e.mesh.extension().string();
      if (ext != ".pcd" && ext != ".ply" && ext != ".obj")
        throw ConfigError(where + ": 'model' mesh must be a .pcd, .ply or .obj file");
    } else {
      throw ConfigError(where + ": 'model' must be box or {mesh: PATH}");
    }
    lib.entries_.push_back(e);
  }
  return lib;
}

const ObjectEntry& ObjectLibrary::at(const std::string& name) const {
  std::string known;
  for (const auto& e : entries_) {
    if (e.name == name) return e;
    if (!known.empty()) known += ", ";
    known += e.name;
  }
  throw ConfigError("--object '" + name + "': not in the object library " + path_.string() + " (known: " + known +
                    "; or box:LxWxH)");
}

Cloud::Ptr sample_model_cloud(const ObjectEntry& e, double spacing_m, std::uint64_t seed) {
  MMT_THROW_UNLESS(spacing_m > 1e-4, "model cloud spacing must be positive");
  if (e.mesh.empty()) return sample_triangles(box_triangles(e.dimensions_m), spacing_m, seed);
  const std::string where = "object '" + e.name + "'";
  if (!fs::exists(e.mesh)) throw ConfigError(where + ": 'model' mesh " + e.mesh.string() + " does not exist");
  Cloud::Ptr raw;
  if (e.mesh.extension() == ".pcd") {
    raw = std::make_shared<Cloud>();
    if (pcl::io::loadPCDFile(e.mesh.string(), *raw) != 0)
      throw ConfigError(where + ": 'model' cloud " + e.mesh.string() + " cannot be read");
  } else {
    raw = sample_triangles(read_mesh(e.mesh, where),
                           spacing_m, seed);
  }
  if (raw->size() < 4) throw ConfigError(where + ": 'model' " + e.mesh.string() + " has fewer than 4 points");
  const Pose to_box = fit_oriented_box(*raw).pose.inverse();
  auto out = std::make_shared<Cloud>();
  out->reserve(raw->size());
  for (const auto& p : raw->points) {
    const Eigen::Vector3d b = to_box * Eigen::Vector3d(p.x, p.y, p.z);
    out->push_back(pcl::PointXYZ(static_cast<float>(b.x()), static_cast<float>(b.y()), static_cast<float>(b.z())));
  }
  return out;
}

Eigen::Vector3d parse_box_object(const std::string& spec) {
  const std::string fix = "; use box:LxWxH in metres, e.g. box:0.21x0.09x0.06";
  if (spec.rfind("box:", 0) != 0) throw ConfigError("--object '" + spec + "': unknown object" + fix);
  if (spec.find(',') != std::string::npos) {  // box:0.21,0.09,0.06: the edges are separated by x
    std::string with_x = spec;
    std::replace(with_x.begin(), with_x.end(), ',', 'x');
    throw ConfigError("--object '" + spec + "': separate a box's edges by 'x', not ',' (commas separate objects): " +
                      with_x);
  }
  const std::vector<double> edges = parse_number_list("--object", std::string_view(spec).substr(4), 3, 'x', fix);
  std::array<double, 3> v{edges[0], edges[1], edges[2]};
  for (double e : v)
    if (!(e > 0.005) || !(e < 2.0))
      throw ConfigError("--object '" + spec + "': edge " + std::to_string(e) + " must be a length in (0.005, 2) m" + fix);
  std::sort(v.begin(), v.end(), std::greater<>());
  return {v[0], v[1], v[2]};
}

std::vector<std::string> split_object_list(const std::string& list) {
  const std::vector<std::string> specs = split_list("--object", list);
  const auto is_number = [](const std::string& s) {
    char* end = nullptr;
    (void)std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size();
  };
  for (std::size_t k = 1; k < specs.size(); ++k) {
    if (specs[k - 1].rfind("box:", 0) != 0 || !is_number(specs[k])) continue;
    std::string box = specs[k - 1];  // the box with the numbers after it joined by x
    for (std::size_t j = k; j < specs.size() && is_number(specs[j]); ++j) box += "x" + specs[j];
    throw ConfigError("--object '" + list + "': separate a box's edges by 'x', not ',' (commas separate objects): " +
                      box);
  }
  return specs;
}

namespace {

// A mesh object: its geometry, its bounding box as its dimensions, and its symmetry ("auto": found when tracked).
void make_mesh_object(ObjectEntry& e, const std::string& symmetry) {
  e.geometry = std::make_shared<TriangleMesh>(load_mesh(e.mesh));
  e.dimensions_m = e.geometry->bounds().sizes();
  e.symmetry_frame = principal_frame(*e.geometry);
  e.symmetry_auto = symmetry == "auto";
  e.symmetry = e.symmetry_auto ? Symmetry::None : parse_symmetry(symmetry);
}

}  // namespace

ObjectEntry resolve_object(const std::string& spec, const fs::path& library, const std::string& symmetry) {
  ObjectEntry e;
  if (spec.rfind("box:", 0) == 0) {
    e.name = spec;
    e.dimensions_m = parse_box_object(spec);
    return e;
  }
  if (spec.rfind("mesh:", 0) == 0) {
    e.mesh = spec.substr(5);
    e.name = e.mesh.stem().string().substr(0, 64);  // the IDL's bound on a name
    make_mesh_object(e, symmetry);
    // Its mass from its volume (a library entry gives its own): a 0.3 kg default made the YCB gelatin box's mesh
    // three times its 97 g, and its push three times as hard to render.
    e.mass_kg = std::clamp(kMeshDensityKgM3 * e.geometry->volume(), 0.01, 10.0);
    return e;
  }
  e = ObjectLibrary::load(library).at(spec);
  const std::string ext = e.mesh.extension().string();
  if (ext != ".obj" && ext != ".ply") {  // the box primitive, or a .pcd model cloud: tracked as the box
    if (!e.mesh.empty() && !fs::is_regular_file(e.mesh))  // PCL's tracker samples it: it must be there
      throw ConfigError("object library " + library.string() + ", entry '" + spec + "': 'model' " + e.mesh.string() +
                        " does not exist");
    return e;
  }
  const Eigen::Vector3d listed = e.dimensions_m;
  try {
    make_mesh_object(e, symmetry == "auto" ? e.library_symmetry : symmetry);
  } catch (const ConfigError& err) {
    throw ConfigError("object library " + library.string() + ", entry '" + spec + "': " + err.what());
  }
  Eigen::Vector3d own = e.dimensions_m;
  std::sort(own.data(), own.data() + 3, std::greater<>());
  if ((own - listed).cwiseAbs().maxCoeff() > 0.005) {
    char sizes[160];
    std::snprintf(sizes, sizeof sizes, "%.3f x %.3f x %.3f m, its mesh %.3f x %.3f x %.3f m", listed.x(), listed.y(),
                  listed.z(), own.x(), own.y(), own.z());
    throw ConfigError("object library " + library.string() + ", entry '" + spec + "': 'dimensions' say " + sizes +
                      " (its bounding box); correct 'dimensions' or the mesh's units (metres)");
  }
  return e;
}

}  // namespace mmt::controlled
