#pragma once
// Helpers shared by the sensing tests: the real-data directory (tests skip when it is absent) and scratch dirs.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/process.hpp"

namespace mmt::controlled::test_support {

inline std::filesystem::path shared_data(const std::string& relative) {
  return std::filesystem::path(MMT_SHARED_DATA_DIR) / relative;
}

}  // namespace mmt::controlled::test_support

//! Skips the test when the file or folder under ../shared/data is missing.
#define SKIP_WITHOUT_DATA(relative)                                                                \
  do {                                                                                             \
    if (!std::filesystem::exists(::mmt::controlled::test_support::shared_data(relative)))          \
      GTEST_SKIP() << "real data absent: " << ::mmt::controlled::test_support::shared_data(relative); \
  } while (false)
