// Tests of the timing instrumentation: the fixed-bucket latency histogram and its percentiles on
// known inputs, its JSON form (what tools/flotilla timing reads), and the control loop's own
// accounting (cycles, warm-up, compute windows, allocations) over real lockstep ticks.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "common/results/timing_json.hpp"
#include "common/rt/latency_histogram.hpp"
#include "firmware/executive/control_loop.hpp"

namespace flotilla {
namespace {

using rt::LatencyHistogram;

constexpr std::int64_t kUs = 1000;

TEST(LatencyHistogram, UniformMicrosecondsGiveTheBucketUpperEdgesAsPercentiles) {
  // GIVEN 1, 2, ..., 1000 us, one sample each (fine 1 us buckets; 1000 us opens the 10 us buckets)
  LatencyHistogram h;
  for (int k = 1; k <= 1000; ++k) h.record_ns(k * kUs);
  // THEN the p-th sample's bucket [v, v+1) gives v+1, never more than the largest sample
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.50), 501.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.90), 901.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 991.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.999), 1000.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 1000.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 1000.0);
  EXPECT_DOUBLE_EQ(h.min_us(), 1.0);
  EXPECT_DOUBLE_EQ(h.mean_us(), 500.5);
}

TEST(LatencyHistogram, CoarserBucketsAboveOneAndTenMillisecondsAndAnOverflow) {
  LatencyHistogram h;
  h.record_ns(5'004 * kUs);    // [5000, 5010) us
  h.record_ns(42'050 * kUs);   // [42000, 42100) us
  h.record_ns(250'000 * kUs);  // overflow: beyond 100 ms
  EXPECT_EQ(LatencyHistogram::bucket_of(5'004 * kUs), LatencyHistogram::kFineBuckets + 400);
  EXPECT_DOUBLE_EQ(LatencyHistogram::lower_edge_us(LatencyHistogram::bucket_of(42'050 * kUs)), 42'000.0);
  EXPECT_EQ(LatencyHistogram::bucket_of(250'000 * kUs), LatencyHistogram::kBucketCount - 1);
  // p33 is the first sample's bucket edge; p50 the second's; p99 the overflow, i.e. the max
  EXPECT_DOUBLE_EQ(h.percentile_us(0.33), 5'010.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.50), 42'100.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 250'000.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 250'000.0);
}

TEST(LatencyHistogram, NegativeLatenciesAreCountedApartAndRecordedAsZero) {
  LatencyHistogram h;
  h.record_ns(-3 * kUs);
  h.record_ns(7 * kUs);
  EXPECT_EQ(h.negative_count(), 1u);
  EXPECT_EQ(h.bucket(0), 1u);
  EXPECT_DOUBLE_EQ(h.min_us(), 0.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 7.0);
}

TEST(LatencyHistogram, AnEmptyHistogramReadsZeroAndResetEmptiesIt) {
  LatencyHistogram h;
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 0.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 0.0);
  h.record_ns(12 * kUs);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.5), 0.0);
}

TEST(HistogramJson, ListsTheNonEmptyBucketsAndTheSummaryThatTheyAddUpTo) {
  LatencyHistogram h;
  for (int k = 0; k < 3; ++k) h.record_ns(20 * kUs);
  h.record_ns(2'345 * kUs);
  h.record_ns(500'000 * kUs);
  const nlohmann::json json = nlohmann::json::parse(histogram_json(h).dump());
  EXPECT_EQ(json["count"], 5);
  EXPECT_EQ(json["p50"], 21.0);
  EXPECT_EQ(json["max"], 500000.0);
  // one entry per non-empty bucket: [lower, upper, count]; the overflow's upper edge is null
  EXPECT_EQ(json["buckets"], nlohmann::json::parse("[[20, 21, 3], [2340, 2350, 1], [100000, null, 1]]")) << json;
}

// A real executive and control loop in lockstep: every tick posted is one step.
TEST(ControlLoopReport, LockstepTicksAreCountedAfterTheWarmUpWithComputeWindowsAndNoAllocation) {
  constexpr std::int64_t kPeriodNs = 10'000'000;  // 100 Hz: windows of 100 cycles
  constexpr std::uint64_t kWarmup = 20;
  constexpr int kTicks = 370;
  ExecutiveConfig config;
  config.vessel_id = 1;
  config.control_period_s = 0.01;
  auto executive = std::make_unique<VesselExecutive>(config);
  auto mailboxes = std::make_unique<VesselMailboxes>();
  rt::RealtimeRequest no_realtime{false, 0, -1, 0};
  auto loop = std::make_unique<ControlLoop>(*executive, *mailboxes, kPeriodNs, true, false, 0, 0, no_realtime, kWarmup);
  std::atomic<bool> keep_running{true};
  std::thread control([&] { loop->run(keep_running, false); });
  StepReport report;
  for (int k = 0; k < kTicks; ++k) {
    mailboxes->tick_ready.post();
    ASSERT_TRUE(mailboxes->report_ready.wait_for_ns(5'000'000'000)) << "tick " << k;
  }
  keep_running = false;
  mailboxes->tick_ready.post();
  control.join();
  const ControlThreadReport& r = loop->report();
  EXPECT_TRUE(r.lockstep);
  EXPECT_EQ(r.stats.cycles, static_cast<std::uint64_t>(kTicks));
  EXPECT_EQ(r.measured_cycles, kTicks - kWarmup);
  EXPECT_EQ(r.compute_time.count(), kTicks - kWarmup);
  EXPECT_EQ(r.wakeup_latency.count(), 0u);  // lockstep: no wall-clock deadlines
  EXPECT_EQ(r.cycles_per_window, 100u);
  EXPECT_EQ(r.compute_window_count, (kTicks - kWarmup) / 100);
  for (std::size_t w = 0; w < r.compute_window_count; ++w) {
    EXPECT_GT(r.compute_windows[w].mean_us, 0.0F);
    EXPECT_LE(r.compute_windows[w].mean_us, r.compute_windows[w].max_us);
  }
  EXPECT_EQ(r.allocations.allocations, 0u);
  EXPECT_FALSE(r.grant.fifo);
  EXPECT_EQ(r.stats.fifo_priority, 0);
}

}  // namespace
}  // namespace flotilla
