// libFuzzer: the object library (YAML). Any file either loads (every entry validated) or throws ConfigError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "common/error.hpp"
#include "domains/controlled/sensing/object_library.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/mmt_fuzz_objects_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  try {
    const auto lib = mmt::controlled::ObjectLibrary::load(path);
    for (const auto& e : lib.entries()) (void)lib.at(e.name);
  } catch (const mmt::ConfigError&) {
  }
  return 0;
}
