#pragma once
// Minimal leveled logging to stderr, prefixed with the node name. Not for real-time threads.
namespace mmt::log {
void set_node(const char* name);
[[gnu::format(printf, 1, 2)]] void info(const char* fmt, ...);
[[gnu::format(printf, 1, 2)]] void warn(const char* fmt, ...);
[[gnu::format(printf, 1, 2)]] void error(const char* fmt, ...);
}  // namespace mmt::log
