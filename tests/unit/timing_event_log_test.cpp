// Tests of the control thread's timing event log (common/rt/timing_event_log.hpp): it keeps the
// first Capacity events in order, counts the rest and the deadlines their overruns missed, and
// never touches the heap (the allocation counter replaces every allocation function in this
// binary); and the real-time control loop's own log: every overrun it counts is in the log or
// in the dropped count, each time-stamped on CLOCK_MONOTONIC within the run.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include "common/rt/allocation_counter.hpp"
#include "common/rt/mono_clock.hpp"
#include "common/rt/timing_event_log.hpp"
#include "firmware/executive/control_loop.hpp"

namespace flotilla {
namespace {

using rt::TimingEventKind;

TEST(TimingEventLog, KeepsTheFirstEventsInOrderAndCountsTheOverflowWithoutAllocating) {
  // GIVEN a log of 8 events, made before counting starts
  auto log = std::make_unique<rt::TimingEventLog<8>>();
  EXPECT_EQ(log->size(), 0u);
  rt::AllocationCounts counts;
  {
    rt::ScopedAllocationCount scope;
    // WHEN 6 overruns (missing k deadlines each) and 6 late wake-ups alternate
    for (std::int64_t k = 1; k <= 6; ++k) {
      log->record_overrun(1000 * k, 10 * k, static_cast<std::uint32_t>(k));
      log->record_late_wakeup(1000 * k + 500, 20 * k);
    }
    counts = scope.counts();
  }
  // THEN the first 8 are kept as recorded, the 4 others counted with their missed deadlines
  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_EQ(counts.frees, 0u);
  ASSERT_EQ(log->size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    const rt::TimingEvent& e = (*log)[k];
    const std::int64_t n = static_cast<std::int64_t>(k / 2 + 1);
    if (k % 2 == 0) {
      EXPECT_EQ(e.kind, TimingEventKind::kOverrun);
      EXPECT_EQ(e.t_ns, 1000 * n);
      EXPECT_EQ(e.late_ns, 10 * n);
      EXPECT_EQ(e.missed, static_cast<std::uint32_t>(n));
    } else {
      EXPECT_EQ(e.kind, TimingEventKind::kLateWakeup);
      EXPECT_EQ(e.t_ns, 1000 * n + 500);
      EXPECT_EQ(e.late_ns, 20 * n);
      EXPECT_EQ(e.missed, 0u);
    }
  }
  EXPECT_EQ(log->dropped(), 4u);           // overruns 5 and 6, wake-ups 5 and 6
  EXPECT_EQ(log->dropped_overruns(), 11u);  // 5 + 6 missed deadlines
}

TEST(TimingEventLog, IsAFixedSizeObject) {
  // The capacity is storage in the object itself: nothing grows, whatever is recorded.
  static_assert(sizeof(rt::TimingEventLog<4096>) >= 4096 * sizeof(rt::TimingEvent));
  static_assert(TimingEventLog::kCapacity == kTimingEventCapacity);
  SUCCEED();
}

// A real-time loop whose period (2 us) is shorter than one step: every cycle overruns and wakes
// late, so that the log fills and overflows within a few milliseconds.
TEST(ControlLoopEvents, EveryOverrunIsLoggedOrCountedAsDroppedWithMonotonicStamps) {
  constexpr std::int64_t kPeriodNs = 2'000;
  ExecutiveConfig config;
  config.vessel_id = 1;
  config.control_period_s = 0.01;
  auto executive = std::make_unique<VesselExecutive>(config);
  auto mailboxes = std::make_unique<VesselMailboxes>();
  const rt::RealtimeRequest no_realtime{false, 0, -1, 0};
  auto loop = std::make_unique<ControlLoop>(*executive, *mailboxes, kPeriodNs, false, false, 0, 0, no_realtime, 0);
  std::atomic<bool> keep_running{true};
  const std::int64_t before_ns = rt::monotonic_now_ns();
  std::thread control([&] { loop->run(keep_running, false); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  keep_running = false;
  control.join();
  const std::int64_t after_ns = rt::monotonic_now_ns();
  const ControlThreadReport& r = loop->report();
  EXPECT_EQ(r.late_wakeup_threshold_ns, kPeriodNs / kLateWakeupThresholdDivisor);
  EXPECT_GT(r.stats.overruns, 0u);
  std::uint64_t logged_overruns = 0;
  std::int64_t previous_ns = before_ns;
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const rt::TimingEvent& e = r.events[k];
    EXPECT_GE(e.t_ns, previous_ns) << "event " << k;  // in the order they happened
    EXPECT_LE(e.t_ns, after_ns) << "event " << k;
    previous_ns = e.t_ns;
    if (e.kind == TimingEventKind::kOverrun) {
      EXPECT_GE(e.late_ns, 0) << "event " << k;
      EXPECT_GE(e.missed, 1u) << "event " << k;
      logged_overruns += e.missed;
    } else {
      EXPECT_GT(e.late_ns, r.late_wakeup_threshold_ns) << "event " << k;
    }
  }
  EXPECT_EQ(logged_overruns + r.events.dropped_overruns(), r.stats.overruns);
  EXPECT_LE(r.events.size(), kTimingEventCapacity);
  EXPECT_EQ(r.allocations.allocations, 0u);  // logging in the loop allocates nothing
}

}  // namespace
}  // namespace flotilla
