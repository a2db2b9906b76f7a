// libFuzzer: the PCD check that guards PCL's reader for pcd: recordings (header parse, then the file's size
// against it). Any file either passes with a self-consistent header or throws ConfigError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/error.hpp"
#include "domains/controlled/sources/pcd_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/mmt_fuzz_pcd_" + std::to_string(::getpid()) + ".pcd";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  try {
    const auto h = mmt::controlled::check_pcd_file(path);
    const bool consistent = h.sizes.size() == h.fields.size() && h.types.size() == h.fields.size() &&
                            h.counts.size() == h.fields.size() && h.points == h.width * h.height &&
                            h.points > 0 && h.point_step > 0 && h.header_bytes <= size;
    if (!consistent) std::abort();  // a header that passes must be one PCL can trust
  } catch (const mmt::ConfigError&) {
  }
  return 0;
}
