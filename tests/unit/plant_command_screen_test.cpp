// Tests of the plant's screening of ActuatorCommands (plant/simulation/command_screen): a command
// must answer a sample the plant sent to that vessel, among the last SentSamples::kWindow ticks;
// genuine streams (every tick, dropouts, old commands in failsafe, lockstep) pass; refusals are
// tallied by cause, the first of each cause reported once.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <ostream>

#include "plant/simulation/command_screen.hpp"

namespace flotilla {

void PrintTo(RejectReason reason, std::ostream* os) { *os << reject_reason_name(reason); }

namespace {

constexpr bool kRealtime = false;
constexpr bool kLockstep = true;
constexpr long long kNoTick = -1;

TEST(PlantCommandScreen, ACommandForASampleNeverSentIsOutsideTheWindow) {
  // GIVEN ticks 0..100 sent to the vessel
  SentSamples sent;
  for (std::uint64_t k = 0; k <= 100; ++k) sent.on_sent(k);
  // WHEN commands answer ticks not sent yet, a huge tick, or one beyond a long long (-1)
  // THEN each is outside the window, in real time and in lockstep
  for (const long long seq : {101LL, 1124LL, 1'000'000'000'000LL, std::numeric_limits<long long>::max(), -1LL}) {
    SCOPED_TRACE(seq);
    EXPECT_EQ(screen_command(sent, seq, kRealtime, kNoTick, 99), RejectReason::kOutsideWindow);
    EXPECT_EQ(screen_command(sent, seq, kLockstep, 100, -1), RejectReason::kOutsideWindow);
  }
  // AND the genuine answer to the newest tick passes (the forgeries moved nothing)
  EXPECT_EQ(screen_command(sent, 100, kRealtime, kNoTick, 99), RejectReason::kAccepted);
  EXPECT_EQ(screen_command(sent, 100, kLockstep, 100, -1), RejectReason::kAccepted);
}

TEST(PlantCommandScreen, OnlyTheLastWindowOfSentTicksIsAnswerable) {
  // GIVEN ticks 0..2000 sent
  SentSamples sent;
  for (std::uint64_t k = 0; k <= 2000; ++k) sent.on_sent(k);
  const auto window = static_cast<long long>(SentSamples::kWindow);
  // THEN the last kWindow ticks are answerable, the one before them not
  EXPECT_EQ(screen_command(sent, 2000 - window + 1, kRealtime, kNoTick, -1), RejectReason::kAccepted);
  EXPECT_EQ(screen_command(sent, 2000 - window, kRealtime, kNoTick, -1), RejectReason::kOutsideWindow);
}

TEST(PlantCommandScreen, ASensorDropoutKeepsTheLastSampleBeforeItAnswerable) {
  // GIVEN ticks 0..500 sent, then a dropout of 30 s (3000 ticks not sent to this vessel)
  SentSamples sent;
  for (std::uint64_t k = 0; k <= 500; ++k) sent.on_sent(k);
  // WHEN the vessel, in failsafe, keeps answering tick 500 THEN its commands pass (repeats too)
  EXPECT_EQ(screen_command(sent, 500, kRealtime, kNoTick, 500), RejectReason::kAccepted);
  EXPECT_EQ(screen_command(sent, 500, kRealtime, kNoTick, 500), RejectReason::kAccepted);
  // AND after the dropout the new ticks pass
  sent.on_sent(3501);
  EXPECT_EQ(screen_command(sent, 3501, kRealtime, kNoTick, 500), RejectReason::kAccepted);
}

TEST(PlantCommandScreen, OrderAsBeforeOlderInRealTimeAnOldTickInLockstep) {
  SentSamples sent;
  for (std::uint64_t k = 0; k <= 50; ++k) sent.on_sent(k);
  EXPECT_EQ(screen_command(sent, 40, kRealtime, kNoTick, 45), RejectReason::kOutOfOrder);
  EXPECT_EQ(screen_command(sent, 45, kRealtime, kNoTick, 45), RejectReason::kAccepted);
  EXPECT_EQ(screen_command(sent, 49, kLockstep, 50, -1), RejectReason::kOutOfOrder);
  // AND in lockstep a second command for the tick is a repeat (it must not count as an answer twice)
  EXPECT_EQ(screen_command(sent, 50, kLockstep, 50, 49), RejectReason::kAccepted);
  EXPECT_EQ(screen_command(sent, 50, kLockstep, 50, 50), RejectReason::kRepeated);
  // AND lockstep's every tick answered in turn
  SentSamples ticks;
  for (long long tick = 0; tick <= 12000; ++tick) {
    ticks.on_sent(static_cast<std::uint64_t>(tick));
    ASSERT_EQ(screen_command(ticks, tick, kLockstep, tick, tick - 1), RejectReason::kAccepted) << tick;
  }
}

TEST(PlantRejectTally, CountsByCauseAndReportsTheFirstOfEach) {
  RejectTally tally;
  EXPECT_TRUE(tally.count(RejectReason::kOutsideWindow));
  EXPECT_FALSE(tally.count(RejectReason::kOutsideWindow));
  EXPECT_TRUE(tally.count(RejectReason::kBadId));
  EXPECT_EQ(tally.of(RejectReason::kOutsideWindow), 2u);
  EXPECT_EQ(tally.of(RejectReason::kBadId), 1u);
  EXPECT_EQ(tally.of(RejectReason::kNonFinite), 0u);
  EXPECT_EQ(tally.rejected(), 3u);
  tally.count(RejectReason::kAccepted);  // not a rejection
  EXPECT_EQ(tally.rejected(), 3u);
}

}  // namespace
}  // namespace flotilla
