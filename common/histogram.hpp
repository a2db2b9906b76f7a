#pragma once
// Log-linear histogram of non-negative integer samples (typically ns). record() is O(1), never allocates and
// never locks, so real-time loops can call it; quantiles have a relative error below 1/128 (~0.8 %); count,
// mean, min and max are exact. Values beyond 2^40 (~18 min in ns) are clamped into the top bucket.
#include <array>
#include <cstdint>

namespace mmt {

class Histogram {
 public:
  void record(std::int64_t value);
  void reset();
  void merge(const Histogram& other);

  std::uint64_t count() const { return count_; }
  double mean() const;
  std::int64_t min() const { return count_ ? min_ : 0; }
  std::int64_t max() const { return count_ ? max_ : 0; }
  //! q in [0, 1]; the representative (midpoint) value of the bucket holding that quantile, 0 when empty.
  std::int64_t quantile(double q) const;
  //! Samples greater than `threshold`, to the bucket resolution: those sharing the threshold's bucket count as not.
  std::uint64_t count_above(std::int64_t threshold) const;

 private:
  static constexpr int kSubBits = 7;
  static constexpr int kMaxBits = 40;
  static constexpr int kBuckets = (kMaxBits - kSubBits + 1) << kSubBits;
  static int bucket_of(std::int64_t v);
  static std::int64_t bucket_mid(int bucket);

  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  std::int64_t min_ = 0;
  std::int64_t max_ = 0;
};

}  // namespace mmt
