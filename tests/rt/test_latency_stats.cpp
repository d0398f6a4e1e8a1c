#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "lsps/rt/latency_stats.hpp"
#include "lsps/rt/rng.hpp"

TEST(LatencyStats, PercentilesMatchSortedSamplesToTheBinResolution) {
  auto stats = std::make_unique<lsps::rt::LatencyStats>();
  lsps::rt::Rng rng(3);
  std::vector<std::int64_t> samples;
  for (int i = 0; i < 50000; ++i) {
    // Exponential-ish latencies around 20 µs with a long tail.
    const auto ns = static_cast<std::int64_t>(-20'000.0 * std::log(rng.uniform01()));
    samples.push_back(ns);
    stats->add(ns);
  }
  std::sort(samples.begin(), samples.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size()))) - 1;
    const double exact_us = static_cast<double>(samples[idx]) / 1000.0;
    // The histogram reports the upper edge of the 1 µs bin holding the exact quantile.
    EXPECT_GT(stats->percentile_us(q), exact_us - 1e-9) << q;
    EXPECT_LE(stats->percentile_us(q), exact_us + 1.0) << q;
  }
  EXPECT_EQ(stats->min_ns(), samples.front());
  EXPECT_EQ(stats->max_ns(), samples.back());
  double sum = 0;
  for (auto s : samples) sum += static_cast<double>(s);
  EXPECT_NEAR(stats->mean_ns(), sum / static_cast<double>(samples.size()), 1e-6);
}

TEST(LatencyStats, OverflowBinKeepsTheMaximum) {
  lsps::rt::LatencyStats* stats = new lsps::rt::LatencyStats;
  stats->add(5'000);
  stats->add(20'000'000);  // 20 ms: beyond the histogram
  EXPECT_EQ(stats->overflow(), 1u);
  EXPECT_EQ(stats->max_ns(), 20'000'000);
  EXPECT_DOUBLE_EQ(stats->percentile_us(1.0), 20'001.0);
  delete stats;
}
