#pragma once
// Lock-free hand-offs between a real-time thread and the rest. Neither allocates after construction.
//  - SeqLock<T>: one writer publishes the latest value; readers copy it without blocking the writer
//    (load() retries while a write is in progress; try_load() gives up after a bounded number of tries, for
//    real-time readers). T must be trivially copyable.
//  - SpscRing<T, N>: single-producer single-consumer FIFO; push() fails (returns false) when full, so the
//    real-time producer never waits — the caller counts the drop.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <type_traits>

namespace mmt {

template <typename T>
class SeqLock {
  static_assert(std::is_trivially_copyable_v<T>, "SeqLock needs a trivially copyable T");

 public:
  void store(const T& value) {
    const auto s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    copy_in(value);
    std::atomic_thread_fence(std::memory_order_release);
    seq_.store(s + 2, std::memory_order_relaxed);
  }

  enum class Read { kValue, kEmpty, kBusy };
  //! Like load(), but a real-time reader gives up after `max_attempts` torn reads (the writer was preempted
  //! mid-store) instead of spinning: kBusy leaves `out` untouched, so the caller keeps its last value.
  Read try_load(T& out, int max_attempts) const {
    for (int i = 0; i < max_attempts; ++i) {
      const auto s0 = seq_.load(std::memory_order_acquire);
      if (s0 == 0) return Read::kEmpty;
      if (s0 & 1u) continue;
      T tmp;
      copy_out(tmp);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) {
        out = tmp;
        return Read::kValue;
      }
    }
    return Read::kBusy;
  }

  //! The latest value, or nothing before the first store().
  std::optional<T> load() const {
    T out;
    for (;;) {
      const Read r = try_load(out, 1024);
      if (r == Read::kValue) return out;
      if (r == Read::kEmpty) return std::nullopt;
    }
  }

  //! Number of completed stores; lets a reader tell whether anything new arrived.
  std::uint64_t version() const { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  // Word-wise relaxed atomic copies keep the data race formally defined.
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);
  void copy_in(const T& v) {
    std::array<std::uint64_t, kWords> tmp{};
    std::memcpy(tmp.data(), &v, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(tmp[i], std::memory_order_relaxed);
  }
  void copy_out(T& v) const {
    std::array<std::uint64_t, kWords> tmp{};
    for (std::size_t i = 0; i < kWords; ++i) tmp[i] = words_[i].load(std::memory_order_relaxed);
    std::memcpy(static_cast<void*>(&v), tmp.data(), sizeof(T));
  }

  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

template <typename T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscRing capacity must be a power of two");
  static_assert(std::is_nothrow_move_assignable_v<T>, "SpscRing needs a nothrow-movable T");

 public:
  bool push(T value) {
    const auto head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == N) return false;
    slots_[head & (N - 1)] = std::move(value);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  std::optional<T> pop() {
    const auto tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return std::nullopt;
    T out = std::move(slots_[tail & (N - 1)]);
    tail_.store(tail + 1, std::memory_order_release);
    return out;
  }

  std::size_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }

 private:
  std::array<T, N> slots_{};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace mmt
