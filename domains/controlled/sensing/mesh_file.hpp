#pragma once
// Strict check of a mesh file before assimp reads it. assimp 5.2 trusts what it reads: a PLY cut before
// `end_header` made it spin for ever, and a face naming a vertex the file does not have tripped an ai_assert
// (an abort) in its triangulation. So the file is read once here first, and refused unless it is complete:
//  - PLY (ascii, binary_little_endian, binary_big_endian 1.0): the header ends with `end_header`; every element
//    has a count and typed properties; `vertex` has scalar x, y and z; `face` has an integer list vertex_indices
//    (or vertex_index); the body holds every instance the header announces (ascii: one line each, every value
//    a number of its type); coordinates are finite; each face has 3 or more corners, all below the vertex count.
//  - OBJ: each `v` has 3 or more finite numbers; each `f` 3 or more corners, and every index (v, vt and vn;
//    negative ones relative to what was read before) names one the file has; at least one face.
// A file that fails is a ConfigError "mesh FILE is refused: FAULT" (the executables exit 2).
#include <filesystem>
#include <string>
#include <string_view>

namespace mmt::controlled {

//! Checks `path` by its extension (.ply or .obj); ConfigError naming the file and the first fault.
void check_mesh_file(const std::filesystem::path& path);

//! The first fault of the PLY file `bytes` in words ("the header ends before end_header", "face 3 names vertex
//! 9 of 8"), or empty when assimp can be given it.
std::string ply_fault(std::string_view bytes);
//! The same for an OBJ file.
std::string obj_fault(std::string_view bytes);

}  // namespace mmt::controlled
