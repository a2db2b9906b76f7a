#pragma once
// Two tiers of errors (after Drake): caller/config mistakes throw with the offending values and map to an exit
// code in main; broken internal invariants abort. Inside real-time loops errors are values, never exceptions.
#include <stdexcept>
#include <string>

namespace mmt {

//! Bad usage or configuration: the user can fix it. main() exits with 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! Something failed at run time (a device, the middleware). main() exits with 1.
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
[[noreturn]] void demand_failed(const char* cond, const char* file, int line, const std::string& msg);
}  // namespace internal

}  // namespace mmt

//! Caller mistake: throws ConfigError("what: condition") when cond is false. Always on.
#define MMT_THROW_UNLESS(cond, what)                                                   \
  do {                                                                                 \
    if (!(cond)) throw ::mmt::ConfigError(std::string(what) + " (violated: " #cond ")"); \
  } while (false)

//! Internal invariant: aborts with a message when cond is false. Always on.
#define MMT_DEMAND(cond, msg)                                                   \
  do {                                                                          \
    if (!(cond)) ::mmt::internal::demand_failed(#cond, __FILE__, __LINE__, msg); \
  } while (false)
