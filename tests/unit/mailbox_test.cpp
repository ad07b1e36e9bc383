// Tests of the real-time hand-off primitives (common/rt): the latest-value mailbox, including a
// two-thread stress test for torn or stale reads, the bounded event ring, and the wake signal.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "common/rt/latest_value.hpp"
#include "common/rt/mono_clock.hpp"

namespace flotilla {
namespace {

struct Sample {
  int id = -1;
  double value = 0.0;
};

// ---- LatestValue -------------------------------------------------------------------------------

TEST(LatestValue, AReadBeforeAnyWriteIsNotFreshAndGivesTheDefault) {
  // GIVEN an empty mailbox and an output holding something else
  rt::LatestValue<Sample> box;
  Sample out{7, 3.5};
  // WHEN the consumer reads THEN nothing fresh, and out is a default-constructed value
  EXPECT_FALSE(box.read(out));
  EXPECT_EQ(out.id, -1);
  EXPECT_EQ(out.value, 0.0);
}

TEST(LatestValue, EachWriteIsFreshForExactlyOneRead) {
  // GIVEN one write
  rt::LatestValue<Sample> box;
  box.write(Sample{1, 1.5});
  Sample out;
  // WHEN read three times THEN the first read is fresh, the others repeat the same value as not fresh
  EXPECT_TRUE(box.read(out));
  EXPECT_EQ(out.id, 1);
  EXPECT_FALSE(box.read(out));
  EXPECT_EQ(out.id, 1);
  out = Sample{};
  EXPECT_FALSE(box.read(out));
  EXPECT_EQ(out.id, 1);
  EXPECT_EQ(out.value, 1.5);
  // AND a second write is fresh again
  box.write(Sample{2, 2.5});
  EXPECT_TRUE(box.read(out));
  EXPECT_EQ(out.id, 2);
}

TEST(LatestValue, TheNewestOfSeveralWritesWins) {
  // GIVEN three writes without a read in between
  rt::LatestValue<Sample> box;
  for (int k = 1; k <= 3; ++k) box.write(Sample{k, 0.5 * k});
  Sample out;
  // WHEN read THEN only the last is seen, once fresh
  EXPECT_TRUE(box.read(out));
  EXPECT_EQ(out.id, 3);
  EXPECT_EQ(out.value, 1.5);
  EXPECT_FALSE(box.read(out));
  EXPECT_EQ(out.id, 3);
}

// Every field carries the same counter: a torn read shows up as unequal fields.
struct Counters {
  std::array<std::uint64_t, 16> fields{};
};

constexpr int kStressReads = 1'000'000;

TEST(LatestValueStress, AConsumerNeverSeesATornOrOlderValue) {
  // GIVEN a producer thread writing ever-increasing counters as fast as it can
  rt::LatestValue<Counters> box;
  std::atomic<bool> started{false};
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    std::uint64_t n = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      Counters c;
      c.fields.fill(++n);
      box.write(c);
      started.store(true, std::memory_order_release);
    }
  });
  while (!started.load(std::memory_order_acquire)) std::this_thread::yield();

  // WHEN the consumer reads a million times
  std::uint64_t previous = 0;
  int torn = 0, went_back = 0, fresh_but_same = 0, changed_but_not_fresh = 0, fresh_reads = 0;
  for (int k = 0; k < kStressReads; ++k) {
    Counters c;
    const bool fresh = box.read(c);
    const std::uint64_t now = c.fields[0];
    for (const std::uint64_t f : c.fields) {
      if (f != now) {
        ++torn;
        break;
      }
    }
    if (now < previous) ++went_back;
    if (fresh) {
      ++fresh_reads;
      if (now == previous) ++fresh_but_same;
    } else if (now != previous) {
      ++changed_but_not_fresh;
    }
    previous = now;
  }
  stop.store(true, std::memory_order_relaxed);
  producer.join();

  // THEN every value was whole, never older than the one before, and "fresh" meant newer
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(went_back, 0);
  EXPECT_EQ(fresh_but_same, 0);
  EXPECT_EQ(changed_but_not_fresh, 0);
  EXPECT_GE(fresh_reads, 1);  // the producer had written before the first read
  EXPECT_GT(previous, 0u);
}

// ---- EventRing ---------------------------------------------------------------------------------

TEST(EventRing, PopsInPushOrderAndIsEmptyAfterwards) {
  // GIVEN three events pushed
  rt::EventRing<int, 8> ring;
  for (int k = 1; k <= 3; ++k) EXPECT_TRUE(ring.push(k));
  // WHEN popped THEN first in, first out, then nothing
  int out = 0;
  for (int k = 1; k <= 3; ++k) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out, k);
  }
  EXPECT_FALSE(ring.pop(out));
  EXPECT_EQ(out, 3);  // a failed pop leaves out alone
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(EventRing, AFullRingDropsNewEventsAndCountsThem) {
  // GIVEN a ring of four, filled
  rt::EventRing<int, 4> ring;
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(ring.push(k));
  // WHEN two more are pushed THEN they are refused and counted, and the first four survive
  EXPECT_FALSE(ring.push(100));
  EXPECT_FALSE(ring.push(101));
  EXPECT_EQ(ring.dropped(), 2u);
  int out = -1;
  ASSERT_TRUE(ring.pop(out));
  EXPECT_EQ(out, 0);
  // AND one pop makes room for exactly one
  EXPECT_TRUE(ring.push(4));
  EXPECT_FALSE(ring.push(102));
  EXPECT_EQ(ring.dropped(), 3u);
  for (int k = 1; k <= 4; ++k) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out, k);
  }
  EXPECT_FALSE(ring.pop(out));
}

TEST(EventRing, OrderHoldsAcrossManyWrapArounds) {
  // GIVEN a ring of four WHEN 1000 events pass through it, three at a time THEN all arrive in order
  rt::EventRing<int, 4> ring;
  int next_in = 0, next_out = 0;
  while (next_in < 1000) {
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(ring.push(next_in++));
    int out = -1;
    while (ring.pop(out)) EXPECT_EQ(out, next_out++);
  }
  EXPECT_EQ(next_out, next_in);
  EXPECT_EQ(ring.dropped(), 0u);
}

// ---- WakeSignal --------------------------------------------------------------------------------

constexpr std::int64_t kShortTimeoutNs = 20'000'000;  // 20 ms
constexpr std::int64_t kLongTimeoutNs = 10'000'000'000;  // 10 s: only reached if the wake-up is lost

TEST(WakeSignal, APostIsConsumedByOneWait) {
  // GIVEN one post
  rt::WakeSignal signal;
  signal.post();
  // WHEN waited for twice THEN the first wait is signalled, the second times out
  EXPECT_TRUE(signal.wait_for_ns(kLongTimeoutNs));
  EXPECT_FALSE(signal.wait_for_ns(kShortTimeoutNs));
}

TEST(WakeSignal, AWaitWithoutPostReturnsFalseAfterAtLeastTheTimeout) {
  // GIVEN no post WHEN waiting 20 ms
  rt::WakeSignal signal;
  const std::int64_t start_ns = rt::monotonic_now_ns();
  const bool signalled = signal.wait_for_ns(kShortTimeoutNs);
  const std::int64_t waited_ns = rt::monotonic_now_ns() - start_ns;
  // THEN it was not signalled and did not return early (no upper bound: the machine is shared)
  EXPECT_FALSE(signalled);
  EXPECT_GE(waited_ns, kShortTimeoutNs);
}

TEST(WakeSignal, APostFromAnotherThreadWakesTheWaiter) {
  // GIVEN a thread that posts after 20 ms
  rt::WakeSignal signal;
  std::thread poster([&] {
    rt::sleep_until_ns(rt::monotonic_now_ns() + kShortTimeoutNs);
    signal.post();
  });
  // WHEN this thread waits up to 10 s THEN it is woken by the post
  EXPECT_TRUE(signal.wait_for_ns(kLongTimeoutNs));
  poster.join();
}

}  // namespace
}  // namespace flotilla
