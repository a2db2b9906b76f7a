// libFuzzer: the mesh loader (load_mesh) on any bytes, as a .ply when they begin with "ply" and as an .obj
// otherwise: the check before assimp (mesh_file.hpp) and assimp itself. Any file must either be refused
// (ConfigError) or give a mesh that passed mesh_fault; never hang (-timeout), abort or crash under the sanitizers.
// Seeds: a box as ascii PLY, binary PLY and OBJ, and the two files that hung and aborted assimp 5.2.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "common/error.hpp"
#include "domains/controlled/sensing/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
  const std::string path = "/tmp/mmt_fuzz_mesh_" + std::to_string(::getpid()) + (ply ? ".ply" : ".obj");
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  try {
    const mmt::controlled::TriangleMesh mesh = mmt::controlled::load_mesh(path);
    if (!mmt::controlled::mesh_fault(mesh).empty()) std::abort();  // a mesh that loads is a valid one
  } catch (const mmt::ConfigError&) {
  }
  return 0;
}
