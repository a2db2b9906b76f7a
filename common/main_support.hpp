#pragma once
// The one place that maps errors to exit codes: 0 ok, 2 bad usage or configuration (ConfigError), 1 runtime
// failure (anything else). Both executables' main() is a call to run_main().
#include <functional>

namespace mmt {
int run_main(const char* node, int argc, char** argv, const std::function<int(int, char**)>& body);
}  // namespace mmt
