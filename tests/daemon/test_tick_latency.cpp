// TickLatency: the window's and the run's maximum and 99th percentile, and the summary
// histogram, from known samples.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "tcestd/daemon/tick_latency.hpp"

using tcestd::daemon::TickLatency;

namespace {

// Nearest-rank 99th percentile of the samples, exact.
std::int64_t exact_p99(std::vector<std::int64_t> v) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(v.size())));
  return v[std::max<std::size_t>(rank, 1) - 1];
}

}  // namespace

TEST_CASE("nothing is published before the first window completes") {
  TickLatency t(100);
  for (int k = 0; k < 99; ++k) t.record(50'000);
  CHECK(t.window().count == 0);
  CHECK(t.window().max_ns == 0);
  CHECK(t.total().count == 99);
  t.record(70'000);
  CHECK(t.window().count == 100);
  CHECK(t.window().max_ns == 70'000);
  // 99 of 100 samples are 50 µs: the p99 is the upper edge of their 20 µs bin, 60 µs.
  CHECK(t.window().p99_ns == 60'000);
}

TEST_CASE("the p99 is never below the exact one, at most one step above, never above the max") {
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> lat(std::log(80e3), 0.6);
  TickLatency t(100);
  std::vector<std::int64_t> window, all;
  for (int k = 0; k < 100 * 50; ++k) {
    const auto ns = static_cast<std::int64_t>(lat(rng));
    window.push_back(ns);
    all.push_back(ns);
    t.record(ns);
    if (window.size() == 100) {
      const TickLatency::Figures& f = t.window();
      REQUIRE(f.count == 100);
      REQUIRE(f.max_ns == *std::max_element(window.begin(), window.end()));
      const std::int64_t p = exact_p99(window);
      REQUIRE(f.p99_ns >= p);
      REQUIRE(f.p99_ns <= p + TickLatency::kStepNs);
      REQUIRE(f.p99_ns <= f.max_ns);
      window.clear();
    }
  }
  const TickLatency::Figures f = t.total();
  CHECK(f.count == all.size());
  CHECK(f.max_ns == *std::max_element(all.begin(), all.end()));
  CHECK(f.p99_ns >= exact_p99(all));
  CHECK(f.p99_ns <= exact_p99(all) + TickLatency::kStepNs);
  // The summary histogram holds every sample once, each in the bin of its edges.
  const auto bins = t.summary_histogram();
  CHECK(std::accumulate(bins.begin(), bins.end(), std::uint64_t{0}) == all.size());
  const auto below_100us = static_cast<std::uint64_t>(
      std::count_if(all.begin(), all.end(), [](std::int64_t v) { return v < 100'000; }));
  CHECK(bins[0] + bins[1] + bins[2] + bins[3] == below_100us);
}

TEST_CASE("latencies beyond the histograms saturate, and the p99 stays at the max") {
  TickLatency t(10);
  for (int k = 0; k < 10; ++k) t.record(40'000'000);  // 40 ms: past a window's last bin
  CHECK(t.window().max_ns == 40'000'000);
  CHECK(t.window().p99_ns == 40'000'000);
  CHECK(t.total().p99_ns == 40'000'000);  // in the run's 100 ms: its bin's edge, capped at the max
  CHECK(t.summary_histogram().back() == 10);
  for (int k = 0; k < 1000; ++k) t.record(150'000'000);  // past the run's last bin too
  CHECK(t.total().p99_ns == 150'000'000);
  t.record(-5);  // a stamp after the send counts as zero
  CHECK(t.summary_histogram().front() == 1);
}
