#pragma once
// What integration tests may assert about host-measured rates: the 1 kHz loop's figures belong to the benchmarks
// (tests/bench, the checks); a test only shows the loop ran at its rate, with a 3x margin over the ±20 Hz a loaded
// 2-core machine was seen to give, so that a busy CI host never fails a correct build.
namespace mmt::test {
inline constexpr double kHapticRateToleranceHz = 60.0;
}  // namespace mmt::test
