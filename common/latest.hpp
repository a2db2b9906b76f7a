#pragma once
// "Latest value wins" hand-off between two non-real-time threads (thesis §4.4: acquisition/preprocessing on
// one thread, tracking on another). put() replaces an unconsumed value and reports it, so the producer can
// count frames the consumer never saw. Uses a mutex: not for the haptic thread (see lockfree.hpp).
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

namespace mmt {

template <typename T>
class LatestSlot {
 public:
  //! Stores `value`; returns true when it replaced a value nobody took.
  bool put(T value) {
    bool replaced;
    {
      std::lock_guard lock(mutex_);
      replaced = value_.has_value();
      value_ = std::move(value);
    }
    cv_.notify_one();
    return replaced;
  }

  //! Waits up to `timeout` for a value; nothing on timeout or once closed and drained.
  std::optional<T> take(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return value_.has_value() || closed_; });
    std::optional<T> out;
    out.swap(value_);
    return out;
  }

  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }

  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_ && !value_.has_value();
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<T> value_;
  bool closed_ = false;
};

}  // namespace mmt
