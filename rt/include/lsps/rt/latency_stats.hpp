// Wake-up latency statistics in fixed memory: exact min / max / mean in nanoseconds, and a
// cyclictest-style histogram of 1 µs bins (0 … kBins-1 µs, plus an overflow bin) from which the
// percentiles are read (resolution 1 µs, upper edge of the bin, like cyclictest's histogram).
#pragma once

#include <cstdint>
#include <limits>

namespace lsps::rt {

class LatencyStats {
 public:
  static constexpr int kBins = 10000;  // 0 … 9999 µs

  void reset() noexcept { *this = LatencyStats{}; }

  void add(std::int64_t latency_ns) noexcept {
    if (latency_ns < 0) latency_ns = 0;  // woke before the deadline (virtual clocks): count as 0
    ++count_;
    sum_ns_ += static_cast<double>(latency_ns);
    if (latency_ns < min_ns_) min_ns_ = latency_ns;
    if (latency_ns > max_ns_) max_ns_ = latency_ns;
    const std::int64_t bin = latency_ns / 1000;
    if (bin >= kBins) {
      ++overflow_;
    } else {
      ++histogram_[bin];
    }
  }

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t min_ns() const noexcept { return count_ ? min_ns_ : 0; }
  std::int64_t max_ns() const noexcept { return count_ ? max_ns_ : 0; }
  double mean_ns() const noexcept { return count_ ? sum_ns_ / static_cast<double>(count_) : 0.0; }
  std::uint64_t overflow() const noexcept { return overflow_; }
  std::uint64_t bin(int us) const noexcept { return histogram_[us]; }

  // Smallest latency L (µs, a bin's upper edge) with at least fraction q of the samples ≤ L.
  // Returns max_ns()/1000 + 1 when the quantile falls in the overflow bin.
  double percentile_us(double q) const noexcept {
    if (count_ == 0) return 0.0;
    const double target = q * static_cast<double>(count_);
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += histogram_[b];
      if (static_cast<double>(seen) >= target) return static_cast<double>(b + 1);
    }
    return static_cast<double>(max_ns_ / 1000 + 1);
  }

 private:
  std::uint64_t count_ = 0;
  double sum_ns_ = 0.0;
  std::int64_t min_ns_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t max_ns_ = 0;
  std::uint64_t overflow_ = 0;
  std::uint64_t histogram_[kBins]{};
};

}  // namespace lsps::rt
