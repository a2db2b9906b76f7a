#include "domains/controlled/sensing/mesh.hpp"

#include <Eigen/Eigenvalues>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "common/error.hpp"
#include "common/log.hpp"
#include "common/signals.hpp"
#include "domains/controlled/sensing/mesh_file.hpp"

namespace mmt::controlled {
namespace {

// Welds vertices closer than a micrometre: one index per position; faces collapsed by it are dropped.
TriangleMesh weld(const std::vector<Eigen::Vector3d>& raw, const std::vector<std::array<int, 3>>& faces) {
  std::map<std::array<std::int64_t, 3>, int> index;
  std::vector<int> remap(raw.size());
  TriangleMesh out;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const std::array<std::int64_t, 3> key{std::llround(raw[i].x() * 1e6), std::llround(raw[i].y() * 1e6),
                                          std::llround(raw[i].z() * 1e6)};
    const auto [it, fresh] = index.emplace(key, static_cast<int>(out.vertices.size()));
    if (fresh) out.vertices.push_back(raw[i]);
    remap[i] = it->second;
  }
  for (const auto& f : faces) {
    const std::array<int, 3> w{remap[static_cast<std::size_t>(f[0])], remap[static_cast<std::size_t>(f[1])],
                               remap[static_cast<std::size_t>(f[2])]};
    // A face whose corners the weld made one is no face (scanned meshes have a few): its edges cancel.
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) out.faces.push_back(w);
  }
  return out;
}

}  // namespace

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d b;
  for (const auto& v : vertices) b.extend(v);
  return b;
}

double TriangleMesh::area() const {
  double a = 0;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    const auto& p = vertices;
    a += 0.5 * (p[static_cast<std::size_t>(t[1])] - p[static_cast<std::size_t>(t[0])])
                   .cross(p[static_cast<std::size_t>(t[2])] - p[static_cast<std::size_t>(t[0])])
                   .norm();
  }
  return a;
}

double TriangleMesh::volume() const {
  double v = 0;
  for (const auto& t : faces)
    v += vertices[static_cast<std::size_t>(t[0])].dot(
             vertices[static_cast<std::size_t>(t[1])].cross(vertices[static_cast<std::size_t>(t[2])])) / 6.0;
  return v;
}

Eigen::Vector3d TriangleMesh::face_normal(std::size_t face) const {
  const auto& t = faces[face];
  const Eigen::Vector3d& a = vertices[static_cast<std::size_t>(t[0])];
  return (vertices[static_cast<std::size_t>(t[1])] - a).cross(vertices[static_cast<std::size_t>(t[2])] - a).normalized();
}

Pose principal_frame(const TriangleMesh& m) {
  // Volume, first and second moments by tetrahedra from the origin: ∫ x xᵀ dV = V/20 (Σ pᵢpᵢᵀ + s sᵀ), s = Σ pᵢ.
  double volume = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& t : m.faces) {
    const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = m.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = m.vertices[static_cast<std::size_t>(t[2])];
    const double v = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    volume += v;
    first += v * s / 4.0;
    second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  Pose frame;
  if (!(std::abs(volume) > 1e-15)) return frame;
  frame.position = first / volume;
  const Eigen::Matrix3d cov = second / volume - frame.position * frame.position.transpose();
  const double off = std::abs(cov(0, 1)) + std::abs(cov(0, 2)) + std::abs(cov(1, 2));
  if (off <= 1e-3 * cov.trace()) return frame;  // its own axes are principal
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  // z: the smallest or the largest moment, whichever stands farther from the middle one.
  const int z = (l(1) - l(0)) > (l(2) - l(1)) ? 0 : 2, x = z == 0 ? 2 : 1;
  Eigen::Matrix3d r;
  r.col(0) = eig.eigenvectors().col(x);
  r.col(2) = eig.eigenvectors().col(z);
  r.col(1) = r.col(2).cross(r.col(0));
  frame.orientation = Eigen::Quaterniond(r).normalized();
  return frame;
}

PrincipalBox principal_box(const TriangleMesh& m) {
  PrincipalBox box;
  box.pose.orientation = principal_frame(m).orientation;
  Eigen::AlignedBox3d b;
  const Eigen::Quaterniond to = box.pose.orientation.conjugate();
  for (const auto& v : m.vertices) b.extend(to * v);
  if (b.isEmpty()) return box;
  box.pose.position = box.pose.orientation * Eigen::Vector3d(b.center());
  box.size_m = b.sizes();
  return box;
}

PrincipalBox object_box(const TriangleMesh& m) {
  const PrincipalBox box = principal_box(m);
  if (m.volume() >= 0.8 * box.size_m.prod()) return box;  // the YCB boxes 0.86-0.89, a can 0.78
  PrincipalBox aligned;
  aligned.pose.position = m.bounds().center();
  aligned.size_m = m.bounds().sizes();
  return aligned;
}

std::string mesh_fault(const TriangleMesh& m) {
  if (m.faces.size() < 4) return "it has " + std::to_string(m.faces.size()) + " faces (a closed mesh has 4 or more)";
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const auto& t = m.faces[f];
    const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
    const double twice_area = (m.vertices[static_cast<std::size_t>(t[1])] - a)
                                  .cross(m.vertices[static_cast<std::size_t>(t[2])] - a)
                                  .norm();
    if (!(twice_area > 1e-12)) return "face " + std::to_string(f) + " is degenerate (no area)";
  }
  // Closed: every directed edge has its reverse in another face. (A few edges shared by more than two faces, as
  // scanned meshes have where thin parts touch, still enclose a volume: the distance field's sign holds.)
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.faces)
    for (int k = 0; k < 3; ++k) ++directed[{t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]}];
  std::size_t open = 0;
  for (const auto& [edge, count] : directed)
    if (directed.find({edge.second, edge.first}) == directed.end()) ++open;
  if (open > 0)
    return std::to_string(open) + " edges are open (each must be shared by two faces: the mesh is not closed); close "
           "its holes (e.g. MeshLab's Close Holes) and export it watertight";
  const Eigen::Vector3d extent = m.bounds().sizes();
  std::ostringstream size;
  size.precision(3);
  size << extent.x() << " x " << extent.y() << " x " << extent.z() << " m";
  // Millimetres read as metres make a mesh a thousand times too large; one too small is in a larger unit, or tiny.
  if (extent.maxCoeff() < 0.01)
    return "it spans " + size.str() + ", below 1 cm: the accepted extent is 1 cm to 1 m, in metres (an object this "
           "small is too small for the depth camera to track; if the file is in another unit, scale it to metres)";
  if (extent.maxCoeff() > 1.0)
    return "it spans " + size.str() + ", above 1 m: the accepted extent is 1 cm to 1 m (is it in millimetres? use "
           "metres)";
  if (m.volume() <= 0) return "its faces point inwards (negative volume): list them counter-clockwise seen from outside";
  return {};
}

TriangleMesh load_mesh(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext != ".obj" && ext != ".ply")
    throw ConfigError("mesh " + path.string() + ": use a Wavefront .obj or a .ply file");
  if (!std::filesystem::exists(path)) throw ConfigError("mesh " + path.string() + " does not exist");
  if (!std::filesystem::is_regular_file(path)) throw ConfigError("mesh " + path.string() + " is not a file");
  check_mesh_file(path);  // assimp trusts the file: a cut PLY header made it spin, a bad face index abort
  Assimp::Importer importer;
  // Texture coordinates and normals are not needed: leaving them out also keeps seams from splitting vertices.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TEXCOORDS |
                                                          aiComponent_COLORS | aiComponent_MATERIALS);
  const aiScene* scene = nullptr;
  {
    const DefaultStopSignals interruptible;  // assimp polls no stop flag: Ctrl-C and SIGTERM end the process
    scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_RemoveComponent |
                                                 aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  }
  if (scene == nullptr || scene->mNumMeshes == 0)
    throw ConfigError("mesh " + path.string() + " cannot be read: " +
                      (scene == nullptr ? importer.GetErrorString() : "it holds no mesh"));
  std::vector<Eigen::Vector3d> raw;
  std::vector<std::array<int, 3>> faces;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const auto base = static_cast<int>(raw.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v)
      raw.emplace_back(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by the triangulation are not surface
      faces.push_back({base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                       base + static_cast<int>(face.mIndices[2])});
    }
  }
  TriangleMesh mesh = weld(raw, faces);
  if (mesh.volume() < 0 && mesh_fault(mesh).find("inwards") != std::string::npos) {
    // Every face listed clockwise (a mirrored export): repaired by turning them all, and said so.
    for (auto& f : mesh.faces) std::swap(f[1], f[2]);
    log::warn("mesh %s: its faces all pointed inwards; turned them outwards (list them counter-clockwise seen from "
              "outside to load it as it is)", path.string().c_str());
  }
  const std::string fault = mesh_fault(mesh);
  if (!fault.empty()) throw ConfigError("mesh " + path.string() + " is refused: " + fault);
  return mesh;
}

SurfaceSamples sample_mesh_surface(const TriangleMesh& mesh, double spacing_m, std::uint64_t seed) {
  std::vector<double> cumulative;
  double area = 0;
  for (const auto& t : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    cumulative.push_back(area += 0.5 * (mesh.vertices[static_cast<std::size_t>(t[1])] - a)
                                           .cross(mesh.vertices[static_cast<std::size_t>(t[2])] - a)
                                           .norm());
  }
  SurfaceSamples out;
  if (area <= 0) return out;
  const auto n = static_cast<std::size_t>(std::clamp(area / (spacing_m * spacing_m), 24.0, 200000.0));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = std::min(static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(),
                                                                      u(rng) * area) - cumulative.begin()),
                            mesh.faces.size() - 1);
    const auto& t = mesh.faces[k];
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    double s = u(rng), r = u(rng);
    if (s + r > 1) s = 1 - s, r = 1 - r;  // fold the square onto the triangle: uniform by area
    out.points.push_back(a + s * (mesh.vertices[static_cast<std::size_t>(t[1])] - a) +
                         r * (mesh.vertices[static_cast<std::size_t>(t[2])] - a));
    out.normals.push_back(mesh.face_normal(k));
  }
  return out;
}

std::vector<Eigen::Vector3d> support_points(const std::vector<Eigen::Vector3d>& points, std::size_t max_points) {
  std::vector<std::size_t> chosen;
  if (points.empty()) return {};
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (std::size_t k = 0; k < max_points; ++k) {  // a Fibonacci sphere of directions
    const double z = 1.0 - 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(max_points);
    const double r = std::sqrt(1.0 - z * z), phi = golden * static_cast<double>(k);
    const Eigen::Vector3d dir(r * std::cos(phi), r * std::sin(phi), z);
    std::size_t best = 0;
    for (std::size_t v = 1; v < points.size(); ++v)
      if (points[v].dot(dir) > points[best].dot(dir)) best = v;
    chosen.push_back(best);
  }
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  std::vector<Eigen::Vector3d> out;
  for (std::size_t v : chosen) out.push_back(points[v]);
  return out;
}

std::vector<Eigen::Vector3d> hull_points(const TriangleMesh& mesh, std::size_t max_points) {
  return support_points(mesh.vertices, max_points);
}

TriangleMesh box_mesh(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  // Two triangles per face, counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({q[0], q[1], q[2]});
    m.faces.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TriangleMesh prism_mesh(const std::vector<Eigen::Vector2d>& outline, double height_m) {
  TriangleMesh m;
  const auto n = static_cast<int>(outline.size());
  for (double z : {-0.5 * height_m, 0.5 * height_m})
    for (const auto& p : outline) m.vertices.emplace_back(p.x(), p.y(), z);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.faces.push_back({i, j, n + j});  // the side, outward for a counter-clockwise outline
    m.faces.push_back({i, n + j, n + i});
  }
  for (int i = 1; i + 1 < n; ++i) {
    m.faces.push_back({0, i + 1, i});          // bottom, facing −z
    m.faces.push_back({n, n + i, n + i + 1});  // top, facing +z
  }
  return m;
}

TriangleMesh builtin_mesh(const std::string& name) {
  if (name == "can") return can_mesh();
  if (name == "bracket") return bracket_mesh();
  throw ConfigError("no built-in mesh '" + name + "'; use can or bracket");
}

void write_obj(const TriangleMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw ConfigError("cannot write the mesh to '" + path + "'; check the directory exists and is writable");
  out << "# mmt built-in mesh, metres\n";
  char line[96];
  for (const Eigen::Vector3d& v : mesh.vertices) {
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
    out << line;
  }
  for (const auto& f : mesh.faces) out << "f " << f[0] + 1 << ' ' << f[1] + 1 << ' ' << f[2] + 1 << '\n';
  if (!out.flush()) throw ConfigError("writing the mesh to '" + path + "' failed (disk full?)");
}

TriangleMesh can_mesh() {
  std::vector<Eigen::Vector2d> outline;
  for (int k = 0; k < 48; ++k) outline.emplace_back(0.033 * std::cos(k * M_PI / 24), 0.033 * std::sin(k * M_PI / 24));
  return prism_mesh(outline, 0.115);
}

TriangleMesh bracket_mesh() {
  // The L's corner at (−70, −45) mm; the outline fans from the inner corner, which sees every other vertex.
  const std::vector<Eigen::Vector2d> outline = {{-0.035, -0.010}, {-0.035, 0.045}, {-0.070, 0.045},
                                                {-0.070, -0.045}, {0.070, -0.045}, {0.070, -0.010}};
  return prism_mesh(outline, 0.05);
}

}  // namespace mmt::controlled
