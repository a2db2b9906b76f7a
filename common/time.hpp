#pragma once
// Time stamps and clocks. Wire stamps are int64 ns of the system clock (CLOCK_REALTIME); loop timing uses
// CLOCK_MONOTONIC. Computation never reads a clock: loops read it and pass times in.
#include <cstdint>

namespace mmt {

using Nanos = std::int64_t;

constexpr Nanos kNanosPerSecond = 1'000'000'000;
constexpr double to_seconds(Nanos ns) { return static_cast<double>(ns) * 1e-9; }
constexpr double to_millis(Nanos ns) { return static_cast<double>(ns) * 1e-6; }
constexpr double to_micros(Nanos ns) { return static_cast<double>(ns) * 1e-3; }
constexpr Nanos from_seconds(double s) { return static_cast<Nanos>(s * 1e9); }

//! System-clock time stamp for samples on the wire (ns since the Unix epoch).
Nanos wall_now_ns();
//! Monotonic time for loop deadlines and durations.
Nanos mono_now_ns();

//! A clock a loop can sleep on. The real one sleeps to absolute CLOCK_MONOTONIC deadlines; tests use a fake.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual Nanos now_ns() = 0;
  //! Blocks until now_ns() >= deadline (returns at once if it already is).
  virtual void sleep_until_ns(Nanos deadline) = 0;
};

//! CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME): no drift from relative sleeps.
class MonotonicClock final : public Clock {
 public:
  Nanos now_ns() override;
  void sleep_until_ns(Nanos deadline) override;
};

}  // namespace mmt
