#include "common/time.hpp"

#include <cerrno>
#include <ctime>

namespace mmt {
namespace {
Nanos read_clock(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<Nanos>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;
}
}  // namespace

Nanos wall_now_ns() { return read_clock(CLOCK_REALTIME); }
Nanos mono_now_ns() { return read_clock(CLOCK_MONOTONIC); }

Nanos MonotonicClock::now_ns() { return read_clock(CLOCK_MONOTONIC); }

void MonotonicClock::sleep_until_ns(Nanos deadline) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / kNanosPerSecond);
  ts.tv_nsec = static_cast<long>(deadline % kNanosPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace mmt
