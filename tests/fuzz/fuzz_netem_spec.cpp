// libFuzzer: the --netem spec parser. Any input either parses or throws ConfigError; a parsed spec round-trips
// through describe() (its documented promise).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "common/error.hpp"
#include "common/netem/netem_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto spec = mmt::netem::parse_netem_spec(text);
    const auto again = mmt::netem::parse_netem_spec(spec.describe());
    if (again.describe() != spec.describe()) std::abort();
  } catch (const mmt::ConfigError&) {
  }
  return 0;
}
