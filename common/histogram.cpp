#include "common/histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace mmt {

int Histogram::bucket_of(std::int64_t v) {
  const auto u = static_cast<std::uint64_t>(std::clamp<std::int64_t>(v, 0, (std::int64_t{1} << kMaxBits) - 1));
  if (u < (1u << kSubBits)) return static_cast<int>(u);
  const int msb = 63 - std::countl_zero(u);  // >= kSubBits
  const int shift = msb - kSubBits + 1;
  const int group = shift;                    // 1 .. kMaxBits - kSubBits
  const auto sub = static_cast<int>(u >> shift) - (1 << (kSubBits - 1));  // 0 .. 2^(kSubBits-1) - 1
  return (1 << kSubBits) + (group - 1) * (1 << (kSubBits - 1)) + sub;
}

std::int64_t Histogram::bucket_mid(int b) {
  if (b < (1 << kSubBits)) return b;
  const int rel = b - (1 << kSubBits);
  const int group = rel / (1 << (kSubBits - 1)) + 1;
  const int sub = rel % (1 << (kSubBits - 1)) + (1 << (kSubBits - 1));
  const std::int64_t lo = static_cast<std::int64_t>(sub) << group;
  return lo + ((std::int64_t{1} << group) >> 1);
}

void Histogram::record(std::int64_t value) {
  const int b = bucket_of(value);
  if (b < kBuckets) ++buckets_[static_cast<std::size_t>(b)];
  if (count_ == 0) {
    min_ = max_ = value;
  } else {
    min_ = std::min(min_, value);
    max_ = std::max(max_, value);
  }
  ++count_;
  sum_ += static_cast<double>(value);
}

void Histogram::reset() { *this = Histogram{}; }

void Histogram::merge(const Histogram& other) {
  if (other.count_ == 0) return;
  for (std::size_t i = 0; i < buckets_.size(); ++i) buckets_[i] += other.buckets_[i];
  min_ = count_ ? std::min(min_, other.min_) : other.min_;
  max_ = count_ ? std::max(max_, other.max_) : other.max_;
  count_ += other.count_;
  sum_ += other.sum_;
}

double Histogram::mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }

std::int64_t Histogram::quantile(double q) const {
  if (count_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += buckets_[static_cast<std::size_t>(b)];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return std::clamp(bucket_mid(b), min_, max_);
  }
  return max_;
}

std::uint64_t Histogram::count_above(std::int64_t threshold) const {
  std::uint64_t n = 0;
  for (int b = bucket_of(threshold) + 1; b < kBuckets; ++b) n += buckets_[static_cast<std::size_t>(b)];
  return n;
}

}  // namespace mmt
