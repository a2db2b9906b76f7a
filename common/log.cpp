#include "common/log.hpp"

#include <cstdarg>
#include <cstdio>
#include <mutex>

namespace mmt::log {
namespace {
const char* g_node = "mmt";
std::mutex g_mutex;

void vlog(const char* level, const char* fmt, va_list args) {
  std::lock_guard lock(g_mutex);
  std::fprintf(stderr, "[%s] %s", g_node, level);
  std::vfprintf(stderr, fmt, args);
  std::fputc('\n', stderr);
}
}  // namespace

void set_node(const char* name) { g_node = name; }

#define MMT_LOG_IMPL(level)   \
  va_list args;               \
  va_start(args, fmt);        \
  vlog(level, fmt, args);     \
  va_end(args)

void info(const char* fmt, ...) { MMT_LOG_IMPL(""); }
void warn(const char* fmt, ...) { MMT_LOG_IMPL("warning: "); }
void error(const char* fmt, ...) { MMT_LOG_IMPL("error: "); }

}  // namespace mmt::log
