// Tests of validation against a forger who sends plausible, self-consistent samples
// (firmware/comms/sample_validation): a huge seq with a consistent stamp, a repeated seq, a
// sample outside the receiver's clock window, FormationCommands that reuse or lower an epoch or
// contradict the mission; and genuine streams (dropouts, restarts, lockstep) still accepted, with
// no signed overflow for sequences near UINT64_MAX and INT64_MAX.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <ostream>

#include "firmware/comms/sample_validation.hpp"
#include "firmware/executive/mailboxes.hpp"

namespace flotilla {

void PrintTo(RejectReason reason, std::ostream* os) { *os << reject_reason_name(reason); }
void PrintTo(MissionVerdict verdict, std::ostream* os) { *os << static_cast<int>(verdict); }

namespace {

constexpr std::int32_t kOwn = 1;
constexpr std::int32_t kNeighbour = 2;
constexpr int kVessels = 4;
constexpr double kPeriodS = 0.01;
constexpr double kDurationS = 120.0;
constexpr std::uint64_t kU64Max = std::numeric_limits<std::uint64_t>::max();
constexpr auto kI64MaxAsSeq = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());

const ValidationLimits kLimits{};

// A self-consistent sample at tick `seq` (stamp = seq x period), running or not.
StateFields sample(std::int32_t id, std::uint64_t seq, bool running = true) {
  StateFields s;
  s.vessel_id = id;
  s.seq = seq;
  s.stamp_s = static_cast<double>(seq) * kPeriodS;
  s.eta = {5.0, -2.0, 0.3};
  s.nu = {0.5, 0.0, 0.01};
  s.running = running;
  return s;
}

StreamHistory after(const StateFields& s) {
  StreamHistory h;
  h.accept(s);
  return h;
}

ReceiverClock clock_at(double now_s) { return ReceiverClock{now_s, kDurationS}; }
const ReceiverClock kNoClock{-1.0, 0.0};

// ---- SensorState -------------------------------------------------------------------------------

TEST(ForgedSensorState, AHugeSelfConsistentSeqIsOutsideTheWindowAndNeverTheReference) {
  // GIVEN the vessel's clock at 10 s (tick 1000 last accepted) and forged samples far ahead,
  // their stamps consistent with their seqs
  const StreamHistory last = after(sample(kOwn, 1000));
  for (const std::uint64_t seq : {std::uint64_t{1'000'000'000'000}, kI64MaxAsSeq, kI64MaxAsSeq + 1, kU64Max - 1, kU64Max}) {
    SCOPED_TRACE(seq);
    const StateFields forged = sample(kOwn, seq);
    // WHEN validated with the clock (real time or lockstep), without a clock, and before the mission is known
    // THEN each is outside the window
    EXPECT_EQ(validate_sensor_sample(forged, kOwn, last, clock_at(10.0), kLimits), RejectReason::kOutsideWindow);
    EXPECT_EQ(validate_sensor_sample(forged, kOwn, StreamHistory{}, kNoClock, kLimits), RejectReason::kOutsideWindow);
    EXPECT_EQ(validate_sensor_sample(forged, kOwn, StreamHistory{}, ReceiverClock{-1.0, kDurationS}, kLimits),
              RejectReason::kOutsideWindow);
  }
  // AND the genuine next sample is still accepted (the forgery became nothing)
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 1001), kOwn, last, clock_at(10.01), kLimits), RejectReason::kAccepted);
}

TEST(ForgedSensorState, TheWindowIsTheLeadAheadOfTheOwnClock) {
  const StreamHistory last = after(sample(kOwn, 1000));
  // GIVEN the own clock at 10 s and a lead of 1 s WHEN samples at 11 s and one tick later arrive
  // THEN the first is within the window, the second outside
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 1100), kOwn, last, clock_at(10.0), kLimits), RejectReason::kAccepted);
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 1101), kOwn, last, clock_at(10.0), kLimits), RejectReason::kOutsideWindow);
  // AND beyond the mission (120 s + 10 s margin) nothing is accepted, whatever the clock says
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 13000), kOwn, StreamHistory{}, ReceiverClock{129.5, kDurationS}, kLimits),
            RejectReason::kAccepted);
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 13001), kOwn, StreamHistory{}, ReceiverClock{129.5, kDurationS}, kLimits),
            RejectReason::kOutsideWindow);
}

TEST(ForgedSensorState, ARepeatedRunningSeqIsRejectedButThePreMissionStateIsNot) {
  // GIVEN tick 1000 accepted WHEN it comes again THEN it is a repeat
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 1000), kOwn, after(sample(kOwn, 1000)), clock_at(10.0), kLimits),
            RejectReason::kRepeated);
  // AND the plant's waiting state (seq 0, not running) is sent again and again: never a repeat
  const StateFields waiting = sample(kOwn, 0, false);
  EXPECT_EQ(validate_sensor_sample(waiting, kOwn, after(waiting), kNoClock, kLimits), RejectReason::kAccepted);
  // AND the mission's tick 0 after it is new
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 0), kOwn, after(waiting), kNoClock, kLimits), RejectReason::kAccepted);
  // AND a "waiting" sample with a sequence is forged (the plant waits with seq 0)
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 500, false), kOwn, after(waiting), kNoClock, kLimits),
            RejectReason::kOutsideWindow);
}

TEST(GenuineSensorState, DropoutsRestartsAndLockstepAreAccepted) {
  // GIVEN real time, anchored at tick 500 (5 s); a sensor dropout of 3 s; the next sample at 8 s
  // and the wall clock 3 s on: accepted (the window moves with the wall clock)
  const StreamHistory before_dropout = after(sample(kOwn, 500));
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 800), kOwn, before_dropout, clock_at(8.0), kLimits), RejectReason::kAccepted);
  // AND a plant that stalled (its clock behind ours) is accepted too
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 501), kOwn, before_dropout, clock_at(9.0), kLimits), RejectReason::kAccepted);
  // AND a restarted plant that went back is out of order until it passes the last accepted
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 495), kOwn, before_dropout, clock_at(5.1), kLimits), RejectReason::kOutOfOrder);
  EXPECT_EQ(validate_sensor_sample(sample(kOwn, 0, false), kOwn, before_dropout, clock_at(5.1), kLimits),
            RejectReason::kOutOfOrder);
  // AND lockstep: 120 s of ticks, each judged by the last accepted one's clock, all accepted
  StreamHistory last = after(sample(kOwn, 0, false));
  for (std::uint64_t tick = 0; tick <= 12000; ++tick) {
    const ReceiverClock lockstep{last.running ? last.stamp_s : -1.0, kDurationS};
    const StateFields s = sample(kOwn, tick);
    ASSERT_EQ(validate_sensor_sample(s, kOwn, last, lockstep, kLimits), RejectReason::kAccepted) << tick;
    last.accept(s);
  }
}

// ---- NavState ----------------------------------------------------------------------------------

TEST(ForgedNavState, AHugeSeqIsOutsideTheWindowWithAndWithoutAClock) {
  const StreamHistory last = after(sample(kNeighbour, 1000));
  for (const std::uint64_t seq : {std::uint64_t{200'000}, kI64MaxAsSeq, kU64Max}) {
    SCOPED_TRACE(seq);
    const StateFields forged = sample(kNeighbour, seq);
    EXPECT_EQ(validate_nav_sample(forged, kOwn, kVessels, last, clock_at(10.0), kLimits), RejectReason::kOutsideWindow);
    EXPECT_EQ(validate_nav_sample(forged, kOwn, kVessels, StreamHistory{}, ReceiverClock{-1.0, kDurationS}, kLimits),
              RejectReason::kOutsideWindow);
  }
  // AND the genuine next one passes
  EXPECT_EQ(validate_nav_sample(sample(kNeighbour, 1001), kOwn, kVessels, last, clock_at(10.0), kLimits),
            RejectReason::kAccepted);
}

TEST(ForgedNavState, AForgeryTakenBeforeWeHadAClockLocksNothingOut) {
  // GIVEN a forged NavState of vessel 2 at 100 s, accepted before we had a clock (within the mission)
  const StateFields forged = sample(kNeighbour, 10000);
  ASSERT_EQ(validate_nav_sample(forged, kOwn, kVessels, StreamHistory{}, ReceiverClock{-1.0, kDurationS}, kLimits),
            RejectReason::kAccepted);
  const StreamHistory last = after(forged);
  // WHEN our clock runs (at 0.5 s) and vessel 2's genuine sample arrives THEN it is accepted:
  // the forged reference lies beyond the window and is no reference
  EXPECT_EQ(validate_nav_sample(sample(kNeighbour, 50), kOwn, kVessels, last, clock_at(0.5), kLimits), RejectReason::kAccepted);
  // AND without our clock the reference still holds (out of order)
  EXPECT_EQ(validate_nav_sample(sample(kNeighbour, 50), kOwn, kVessels, last, ReceiverClock{-1.0, kDurationS}, kLimits),
            RejectReason::kOutOfOrder);
}

TEST(ForgedNavState, ASeqThatStopsAdvancingIsARepeatSoTheNeighbourGoesSilent) {
  // GIVEN vessel 2 in failsafe republishing tick 1000 WHEN it arrives again THEN it is a repeat
  // (the comms never refreshes received_ns: after fleet.nav_timeout_ms the executive treats it as silent)
  const StreamHistory last = after(sample(kNeighbour, 1000));
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(validate_nav_sample(sample(kNeighbour, 1000), kOwn, kVessels, last, clock_at(10.0 + 0.01 * k), kLimits),
              RejectReason::kRepeated);
  // AND the waiting state before the mission (seq 0, mode waiting) is not a repeat
  const StateFields waiting = sample(kNeighbour, 0, false);
  EXPECT_EQ(validate_nav_sample(waiting, kOwn, 0, after(waiting), clock_at(0.0), kLimits), RejectReason::kAccepted);
  // AND tick 0 of the running mission after it is new, tick 0 again is a repeat
  EXPECT_EQ(validate_nav_sample(sample(kNeighbour, 0), kOwn, kVessels, after(waiting), clock_at(0.0), kLimits),
            RejectReason::kAccepted);
  EXPECT_EQ(validate_nav_sample(sample(kNeighbour, 0), kOwn, kVessels, after(sample(kNeighbour, 0)), clock_at(0.0), kLimits),
            RejectReason::kRepeated);
  // AND a vessel waiting after the mission, its seq stuck, is a repeat too
  const StateFields stopped = sample(kNeighbour, 12000, false);
  EXPECT_EQ(validate_nav_sample(stopped, kOwn, kVessels, after(stopped), clock_at(120.0), kLimits), RejectReason::kRepeated);
}

// ---- no signed overflow ------------------------------------------------------------------------

TEST(TicksToNs, SaturatesInsteadOfOverflowing) {
  constexpr std::int64_t kPeriodNs = 10'000'000;
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(ticks_to_ns(0, kPeriodNs), 0);
  EXPECT_EQ(ticks_to_ns(12000, kPeriodNs), 120'000'000'000LL);
  const auto largest = static_cast<std::uint64_t>(kMax / kPeriodNs);
  EXPECT_EQ(ticks_to_ns(largest, kPeriodNs), static_cast<std::int64_t>(largest) * kPeriodNs);
  EXPECT_EQ(ticks_to_ns(largest + 1, kPeriodNs), kMax);
  EXPECT_EQ(ticks_to_ns(kI64MaxAsSeq, kPeriodNs), kMax);
  EXPECT_EQ(ticks_to_ns(kU64Max, kPeriodNs), kMax);
  EXPECT_EQ(ticks_to_ns(kI64MaxAsSeq, 1), kMax);
  EXPECT_EQ(ticks_to_ns(kU64Max, 1), kMax);
}

// ---- FormationCommand --------------------------------------------------------------------------

constexpr std::uint8_t kWaiting = 0, kRunning = 1, kStopped = 2;
MissionClaim claim(std::uint32_t epoch, std::uint8_t state, int vessels = kVessels, double duration_s = kDurationS) {
  return MissionClaim{true, epoch, state, vessels, duration_s};
}

TEST(FormationCommandAcceptance, TheGatewaysSequenceAndItsRepeatsAreAccepted) {
  // GIVEN no mission, then the gateway's epochs 1 waiting, 2 running, 3 stopped
  EXPECT_EQ(judge_formation_command(MissionClaim{}, claim(1, kWaiting), false), MissionVerdict::kNew);
  EXPECT_EQ(judge_formation_command(claim(1, kWaiting), claim(2, kRunning), false), MissionVerdict::kNew);
  // AND its once-a-second republication (or a rejoining gateway's) of the same epoch: a no-op
  EXPECT_EQ(judge_formation_command(claim(2, kRunning), claim(2, kRunning), true), MissionVerdict::kSame);
  // AND stopping the running mission with the same count and duration
  EXPECT_EQ(judge_formation_command(claim(2, kRunning), claim(3, kStopped), false), MissionVerdict::kNew);
  // AND a late joiner's first command is whatever is in force
  EXPECT_EQ(judge_formation_command(MissionClaim{}, claim(2, kRunning), false), MissionVerdict::kNew);
}

TEST(FormationCommandAcceptance, ForgedCommandsAreRefusedWithTheirCause) {
  const MissionClaim running = claim(2, kRunning);
  // a lower epoch
  EXPECT_EQ(judge_formation_command(running, claim(1, kWaiting), false), MissionVerdict::kOlderEpoch);
  // the same epoch with other content
  EXPECT_EQ(judge_formation_command(running, claim(2, kRunning), false), MissionVerdict::kRefused);
  EXPECT_EQ(judge_formation_command(running, claim(2, kStopped), false), MissionVerdict::kRefused);
  // a higher epoch contradicting the mission's vessel count or duration
  EXPECT_EQ(judge_formation_command(running, claim(3, kRunning, 3), false), MissionVerdict::kRefused);
  EXPECT_EQ(judge_formation_command(running, claim(3, kStopped, 5), false), MissionVerdict::kRefused);
  EXPECT_EQ(judge_formation_command(running, claim(3, kRunning, kVessels, 600.0), false), MissionVerdict::kRefused);
  EXPECT_EQ(judge_formation_command(claim(1, kWaiting), claim(2, kRunning, kVessels, 60.0), false), MissionVerdict::kRefused);
  // a running mission sent back to waiting
  EXPECT_EQ(judge_formation_command(running, claim(3, kWaiting), false), MissionVerdict::kRefused);
  // the highest epoch is no way around it either
  EXPECT_EQ(judge_formation_command(running, claim(std::numeric_limits<std::uint32_t>::max(), kRunning, 2), false),
            MissionVerdict::kRefused);
}

}  // namespace
}  // namespace flotilla
