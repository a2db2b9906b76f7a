#pragma once
// expect_config_error(f, fragment): f must throw mmt::ConfigError whose message contains `fragment` — the
// tests' one check that bad input is refused with a message naming it.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "common/error.hpp"

namespace mmt::test {

inline void expect_config_error(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "expected a ConfigError containing '" << fragment << "'";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace mmt::test
