// libFuzzer: the ground_truth.motion reader of pcd: recordings (one row-major 3x4 [R|t] per line). Any file either
// reads or throws ConfigError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "common/error.hpp"
#include "domains/controlled/sensing/sources/pcd_sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/mmt_fuzz_motion_" + std::to_string(::getpid()) + ".motion";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  try {
    (void)mmt::controlled::read_motion_file(path);
  } catch (const mmt::ConfigError&) {
  }
  return 0;
}
