#pragma once
// Helpers shared by the sensing tests: the real-data directory (tests skip when it is absent), scratch dirs, and
// what the mesh loader says when it refuses a file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/error.hpp"
#include "domains/controlled/sensing/mesh.hpp"
#include "tests/support/process.hpp"

namespace mmt::controlled::test_support {

inline std::filesystem::path shared_data(const std::string& relative) {
  return std::filesystem::path(MMT_SHARED_DATA_DIR) / relative;
}

//! Why load_mesh refuses `p` (its ConfigError's message), or "" when it loads.
inline std::string mesh_refusal(const std::filesystem::path& p) {
  try {
    load_mesh(p);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace mmt::controlled::test_support

//! Skips the test when the file or folder under ../shared/data is missing.
#define SKIP_WITHOUT_DATA(relative)                                                                \
  do {                                                                                             \
    if (!std::filesystem::exists(::mmt::controlled::test_support::shared_data(relative)))          \
      GTEST_SKIP() << "real data absent: " << ::mmt::controlled::test_support::shared_data(relative); \
  } while (false)
