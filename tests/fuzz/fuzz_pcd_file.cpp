// libFuzzer: the PCD check that guards PCL's reader for pcd: recordings (header parse, then the file's size
// against it). Any file either throws ConfigError, or passes with a self-consistent header and is then read
// exactly as PcdSource does (read_pcd_cloud) under the sanitizers: whatever the check lets through must not crash
// PCL, and is either refused (RuntimeError) or gives the announced number of points.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/error.hpp"
#include "domains/controlled/sensing/sources/pcd_header.hpp"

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
    mmt::controlled::Cloud cloud;
    mmt::controlled::read_pcd_cloud(path, h, cloud);
    if (cloud.size() != h.points) std::abort();
  } catch (const mmt::ConfigError&) {
  } catch (const mmt::RuntimeError&) {  // PCL refused the data, or decoded another amount: refused, no crash
  }
  return 0;
}
