#pragma once
// wait_for(condition, timeout): polls `condition` every 10 ms until it holds (true) or `timeout` passed (false) —
// the tests' one way to wait for DDS discovery and delivery without assuming how long they take.
#include <chrono>
#include <functional>
#include <thread>

namespace mmt::test {

inline bool wait_for(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace mmt::test
