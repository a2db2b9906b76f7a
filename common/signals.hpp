#pragma once
// SIGINT/SIGTERM turn into a stop request that loops poll; the handler only stores an atomic flag.
#include <csignal>

namespace mmt {
void install_stop_signals();
bool stop_requested();
void request_stop();

//! While alive, SIGINT and SIGTERM take their default action (they end the process at once): for blocking work
//! that cannot poll stop_requested(), such as a third-party file import. The previous handlers are back after.
//! A stop requested before it ends the process as soon as it is built.
class DefaultStopSignals {
 public:
  DefaultStopSignals();
  ~DefaultStopSignals();
  DefaultStopSignals(const DefaultStopSignals&) = delete;
  DefaultStopSignals& operator=(const DefaultStopSignals&) = delete;

 private:
  struct sigaction int_ {}, term_ {};
};
}  // namespace mmt
