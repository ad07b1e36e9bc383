// A latency histogram with fixed buckets and constant memory, recorded from a real-time thread
// (no heap, no locks, noexcept): 1 us buckets up to 1 ms, 10 us buckets up to 10 ms, 100 us
// buckets up to 100 ms, one overflow bucket. Percentiles are read off the buckets: the upper edge
// of the bucket that holds the p-th sample (never more than the largest sample seen).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

namespace flotilla::rt {

class LatencyHistogram {
 public:
  static constexpr int kFineBuckets = 1000;    // [0, 1000) us by 1 us
  static constexpr int kMediumBuckets = 900;   // [1, 10) ms by 10 us
  static constexpr int kCoarseBuckets = 900;   // [10, 100) ms by 100 us
  static constexpr int kBucketCount = kFineBuckets + kMediumBuckets + kCoarseBuckets + 1;  // + overflow

  void record_ns(std::int64_t ns) noexcept {
    if (ns < 0) {
      ++negative_;
      ns = 0;
    }
    ++buckets_[static_cast<std::size_t>(bucket_of(ns))];
    ++count_;
    sum_ns_ += static_cast<double>(ns);
    max_ns_ = std::max(max_ns_, ns);
    min_ns_ = std::min(min_ns_, ns);
  }

  void reset() noexcept { *this = LatencyHistogram{}; }

  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t negative_count() const noexcept { return negative_; }  // recorded as 0
  double max_us() const noexcept { return count_ ? static_cast<double>(max_ns_) * 1e-3 : 0.0; }
  double min_us() const noexcept { return count_ ? static_cast<double>(min_ns_) * 1e-3 : 0.0; }
  double mean_us() const noexcept { return count_ ? sum_ns_ / static_cast<double>(count_) * 1e-3 : 0.0; }

  // p in [0, 1]: the smallest bucket upper edge below which at least p of the samples lie.
  double percentile_us(double p) const noexcept {
    if (count_ == 0) return 0.0;
    const double target = std::clamp(p, 0.0, 1.0) * static_cast<double>(count_);
    std::uint64_t cumulative = 0;
    for (int b = 0; b < kBucketCount; ++b) {
      cumulative += buckets_[static_cast<std::size_t>(b)];
      if (static_cast<double>(cumulative) >= target && cumulative > 0) {
        return std::min(upper_edge_us(b), max_us());
      }
    }
    return max_us();
  }

  std::uint64_t bucket(int b) const noexcept { return buckets_[static_cast<std::size_t>(b)]; }
  static double lower_edge_us(int b) noexcept {
    if (b < kFineBuckets) return b;
    if (b < kFineBuckets + kMediumBuckets) return 1000.0 + 10.0 * (b - kFineBuckets);
    if (b < kBucketCount - 1) return 10000.0 + 100.0 * (b - kFineBuckets - kMediumBuckets);
    return 100000.0;
  }
  static double upper_edge_us(int b) noexcept {
    return b < kBucketCount - 1 ? lower_edge_us(b + 1) : std::numeric_limits<double>::infinity();
  }
  static int bucket_of(std::int64_t ns) noexcept {
    const std::int64_t us = ns / 1000;
    if (us < 1000) return static_cast<int>(us);
    if (us < 10000) return kFineBuckets + static_cast<int>((us - 1000) / 10);
    if (us < 100000) return kFineBuckets + kMediumBuckets + static_cast<int>((us - 10000) / 100);
    return kBucketCount - 1;
  }

 private:
  std::array<std::uint64_t, kBucketCount> buckets_{};
  std::uint64_t count_ = 0;
  std::uint64_t negative_ = 0;
  double sum_ns_ = 0.0;
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = std::numeric_limits<std::int64_t>::max();
};

}  // namespace flotilla::rt
