#include "common/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace mmt::internal {

void demand_failed(const char* cond, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "mmt: internal invariant violated at %s:%d: %s (%s)\n", file, line, cond, msg.c_str());
  std::abort();
}

}  // namespace mmt::internal
