#pragma once
// SIGINT/SIGTERM turn into a stop request that loops poll; the handler only stores an atomic flag.
namespace mmt {
void install_stop_signals();
bool stop_requested();
void request_stop();
}  // namespace mmt
