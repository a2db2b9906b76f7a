#include "common/main_support.hpp"

#include <cstdio>
#include <exception>

#include "common/error.hpp"
#include "common/log.hpp"
#include "common/signals.hpp"

namespace mmt {

int run_main(const char* node, int argc, char** argv, const std::function<int(int, char**)>& body) {
  log::set_node(node);
  install_stop_signals();
  try {
    return body(argc, argv);
  } catch (const ConfigError& e) {
    log::error("%s", e.what());
    return 2;
  } catch (const std::exception& e) {
    log::error("%s", e.what());
    return 1;
  }
}

}  // namespace mmt
