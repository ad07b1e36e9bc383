// Tests of the gateway's telemetry log and start-up tracker (gateway/recording, no DDS):
// de-duplicating mode transitions from Telemetry, counting restarts, telemetry.csv and modes.csv
// rows, and deciding when the fleet is up.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "gateway/recording/startup_tracker.hpp"
#include "gateway/recording/telemetry_log.hpp"
#include "gateway/recording/truth_assembler.hpp"

namespace flotilla::gateway {
namespace {

constexpr double kExact = 1e-12;

TelemetryRecord telemetry(std::int32_t vessel, std::uint64_t seq, std::uint32_t total,
                          const std::vector<ModeTransitionRecord>& recent) {
  TelemetryRecord r;
  r.vessel_id = vessel;
  r.seq = seq;
  r.cycles = seq * 20;
  r.transition_count = total;
  r.recent_transition_count = static_cast<std::uint16_t>(recent.size());
  for (std::size_t k = 0; k < recent.size(); ++k) r.recent_transitions[k] = recent[k];
  return r;
}

ModeTransitionRecord transition(double t_s, std::uint8_t from, std::uint8_t to) { return {t_s, from, to, 0x1}; }

TEST(TelemetryLog, EachTransitionIsLoggedOnceAcrossRepeatedWindows) {
  // GIVEN a vessel whose telemetry repeats its sliding window of recent transitions
  TelemetryLog log(2);
  const auto a = transition(0.5, 0, 1), b = transition(3.0, 1, 2), c = transition(4.0, 2, 1);
  log.add(telemetry(1, 1, 1, {a}));
  log.add(telemetry(1, 2, 1, {a}));
  log.add(telemetry(1, 3, 3, {a, b, c}));
  log.add(telemetry(1, 4, 3, {a, b, c}));
  log.add(telemetry(2, 1, 1, {a}));
  // THEN 3 + 1 transitions, in arrival order, none missed
  ASSERT_EQ(log.transitions().size(), 4u);
  EXPECT_EQ(log.transitions()[0].index, 0u);
  EXPECT_EQ(log.transitions()[1].transition.to_mode, 2);
  EXPECT_EQ(log.transitions()[2].index, 2u);
  EXPECT_EQ(log.transitions()[3].vessel, 2);
  EXPECT_EQ(log.transitions_missed(), 0u);
  EXPECT_EQ(log.samples(), 5u);
}

TEST(TelemetryLog, TransitionsThatFellOutOfTheWindowAreCountedAsMissed) {
  // GIVEN 11 transitions of which the telemetry carries only the newest 8
  TelemetryLog log(1);
  std::vector<ModeTransitionRecord> newest;
  for (int k = 3; k < 11; ++k) newest.push_back(transition(k, 1, 2));
  log.add(telemetry(1, 1, 11, newest));
  EXPECT_EQ(log.transitions().size(), 8u);
  EXPECT_EQ(log.transitions().front().index, 3u);
  EXPECT_EQ(log.transitions_missed(), 3u);
}

TEST(TelemetryLog, ARestartedVesselCountsAfreshAndItsCountersAreCarried) {
  // GIVEN a vessel with 2 transitions and 5 overruns, which then restarts (its counters drop)
  TelemetryLog log(1);
  TelemetryRecord before = telemetry(1, 50, 2, {transition(1.0, 0, 1), transition(2.0, 1, 2)});
  before.overruns = 5;
  before.rejected_bad_stamp = 4;
  log.add(before);
  TelemetryRecord after = telemetry(1, 1, 1, {transition(30.0, 0, 1)});
  after.overruns = 1;
  log.add(after);
  // THEN its new first transition is logged and the fleet totals include both runs
  EXPECT_EQ(log.restarts(), 1u);
  ASSERT_EQ(log.transitions().size(), 3u);
  EXPECT_NEAR(log.transitions().back().transition.stamp_s, 30.0, kExact);
  EXPECT_EQ(log.overruns_total(), 6u);
  EXPECT_EQ(log.rejected_total(), 4u);
}

TEST(TelemetryLog, NavStatesDeliveredPerSecondCountOnlyTheRunningMission) {
  TelemetryLog log(2);
  EXPECT_TRUE(std::isnan(log.nav_delivered_per_s().first));
  // vessel 1: 500 delivered while waiting, then 300 more in 1 s of the running mission, then 600 in 2 s
  const auto sample = [](std::int32_t vessel, std::uint64_t seq, std::uint8_t mode, double t_s, std::uint64_t delivered) {
    TelemetryRecord r = telemetry(vessel, seq, 0, {});
    r.mode = mode;
    r.stamp_s = t_s;
    r.nav_states_delivered = delivered;
    return r;
  };
  log.add(sample(1, 1, 0, 0.0, 500));
  log.add(sample(1, 2, 1, 1.0, 800));
  log.add(sample(1, 3, 1, 3.0, 1400));
  // vessel 2: one running sample only, left out
  log.add(sample(2, 1, 1, 1.0, 100));
  auto [mean, largest] = log.nav_delivered_per_s();
  EXPECT_DOUBLE_EQ(mean, 300.0);
  EXPECT_DOUBLE_EQ(largest, 300.0);
  // vessel 2: 100 more in 0.5 s
  log.add(sample(2, 2, 2, 1.5, 200));
  std::tie(mean, largest) = log.nav_delivered_per_s();
  EXPECT_DOUBLE_EQ(mean, 250.0);
  EXPECT_DOUBLE_EQ(largest, 300.0);
}

TEST(TelemetryLog, RefusesUnknownVesselsAndFormatsRowsAndModes) {
  TelemetryLog log(2);
  EXPECT_FALSE(log.add(telemetry(3, 1, 0, {})));
  EXPECT_FALSE(log.add(telemetry(0, 1, 0, {})));
  TelemetryRecord r = telemetry(2, 7, 0, {});
  r.stamp_s = 1.5;
  r.mode = 2;
  r.neighbour_count = 1;
  r.obstacle_count = 2;
  r.rejected_non_finite = 3;
  r.saturated_steps = 12;
  r.reentries = 2;
  r.reentry_left_s = 4.25;
  r.theta_hat_norm = 7.5;
  r.rejected_repeated = 5;
  r.rejected_outside_window = 6;
  r.rejected_mission_refused = 7;
  r.nav_states_delivered = 8;
  EXPECT_TRUE(log.add(r));
  EXPECT_EQ(telemetry_csv_row(r), "1.500000,2,degraded,140,0,0.000,0.000,0.000,1,3,0,0,0,0,0,0,0,0,2,12,2,4.250,7.5,5,6,7,8\n");
  EXPECT_EQ(std::string(kTelemetryHeader).find("t_s,vessel,mode,cycles,overruns,"), 0u);
  EXPECT_EQ(mode_name(0), "waiting");
  EXPECT_EQ(mode_name(3), "failsafe");
  EXPECT_EQ(mode_name(9), "mode_9");
  EXPECT_EQ(mode_letter(1), 'N');

  // modes.csv: ordered by time, mode names
  log.add(telemetry(1, 1, 2, {transition(2.0, 1, 2), transition(3.0, 2, 3)}));
  log.add(telemetry(2, 8, 1, {transition(0.5, 0, 1)}));
  const std::string path = (std::filesystem::temp_directory_path() / ("gateway_recording_test_modes." + std::to_string(::getpid()) + ".csv")).string();
  std::string error;
  ASSERT_TRUE(log.write_modes_csv(path, error)) << error;
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_EQ(text.str(),
            "t_s,vessel,from_mode,to_mode,reason\n"
            "0.500000,2,waiting,nominal,1\n"
            "2.000000,1,nominal,degraded,1\n"
            "3.000000,1,degraded,failsafe,1\n");
  std::filesystem::remove(path);
}

// A vessel's Telemetry as the start-up reads it: ready but for what the test says.
TelemetryRecord readiness(std::int32_t vessel, std::uint16_t neighbours, bool holds_mission = true,
                          bool sensor_heard = true) {
  TelemetryRecord r;
  r.vessel_id = vessel;
  r.neighbour_count = neighbours;
  r.mission_epoch = holds_mission ? 1 : 0;
  r.sensor_heard = sensor_heard;
  return r;
}

VesselTruth truth_of(std::int32_t vessel, bool commands_heard = true) {
  VesselTruth t;
  t.vessel_id = vessel;
  t.commands_heard = commands_heard;
  return t;
}

TEST(StartupTracker, UpWhenEveryVesselSeesAllOthersAndThePlantSentTruthOfAll) {
  StartupTracker startup(3);
  EXPECT_FALSE(startup.fleet_up());
  EXPECT_EQ(startup.progress(), "vessels up 0/3, plant not up");
  startup.note_telemetry(readiness(1, 2));
  startup.note_telemetry(readiness(2, 1));  // sees only one of its two neighbours
  startup.note_truth(truth_of(1));
  EXPECT_EQ(startup.vessels_up(), 1);
  EXPECT_EQ(startup.progress(), "vessels up 1/3, plant: truth of 1/3 vessels");
  EXPECT_EQ(startup.missing(),
            "vessel 2: sees 1/2 neighbours; vessel 3: no telemetry; plant: no truth of vessel(s) 2, 3");
  startup.note_telemetry(readiness(2, 2));
  startup.note_telemetry(readiness(3, 2));
  startup.note_truth(truth_of(2));
  startup.note_truth(truth_of(3));
  startup.note_truth(truth_of(4));         // ignored: no vessel 4
  startup.note_telemetry(readiness(0, 2));  // ignored
  EXPECT_TRUE(startup.fleet_up());
  EXPECT_EQ(startup.progress(), "vessels up 3/3, plant up");
  // The newest telemetry counts: a vessel that loses a neighbour is no longer up
  startup.note_telemetry(readiness(3, 1));
  EXPECT_FALSE(startup.fleet_up());
}

TEST(StartupTracker, VesselsHeardCountsAnyTelemetry) {
  // GIVEN 4 vessels; WHEN vessel 2 sees nobody yet and vessel 4 sees everyone
  StartupTracker tracker(4);
  tracker.note_telemetry(readiness(2, 0));
  tracker.note_telemetry(readiness(4, 3));
  tracker.note_telemetry(readiness(9, 3));  // not of this fleet
  // THEN both are heard, only vessel 4 is up
  EXPECT_EQ(tracker.vessels_heard(), 2);
  EXPECT_EQ(tracker.vessels_up(), 1);
}

TEST(StartupTracker, AVesselIsUpWhenItHearsTheCountExpectedOfIt) {
  // GIVEN 3 vessels of a limited neighbourhood: vessel 1 must hear 1, vessel 2 two, vessel 3 one
  StartupTracker tracker(3, {1, 2, 1});
  tracker.note_telemetry(readiness(1, 1));
  tracker.note_telemetry(readiness(2, 1));
  tracker.note_telemetry(readiness(3, 1));
  // THEN vessels 1 and 3 are up, vessel 2 is missing one
  EXPECT_EQ(tracker.vessels_up(), 2);
  EXPECT_NE(tracker.missing().find("vessel 2: sees 1/2 neighbours"), std::string::npos) << tracker.missing();
}

TEST(StartupTracker, WaitsForEveryLinkTheMissionNeedsToCarryData) {
  // GIVEN 2 vessels that hear each other and a plant that sent truth of both (seen in a secure CI
  // run: vessel 4 got the running mission 2.6 s after the others, and stood still while they went)
  StartupTracker tracker(2);
  tracker.note_truth(truth_of(1));
  tracker.note_truth(truth_of(2, false));                  // the plant has no command of vessel 2
  tracker.note_telemetry(readiness(1, 1, false));           // vessel 1: no FormationCommand yet
  tracker.note_telemetry(readiness(2, 1, true, false));     // vessel 2: no SensorState yet
  // THEN nobody is up, and each missing link is named
  EXPECT_EQ(tracker.vessels_up(), 0);
  EXPECT_FALSE(tracker.plant_up());
  EXPECT_EQ(tracker.progress(), "vessels up 0/2, plant: hears 1/2 vessels");
  EXPECT_EQ(tracker.missing(), "vessel 1: no mission (FormationCommand) yet; vessel 2: no SensorState yet; "
                               "plant: no commands from vessel(s) 2");
  // WHEN each link carries data THEN the fleet is up; a later truth without the flag (a restarted
  // plant's) does not take back a vessel already heard
  tracker.note_telemetry(readiness(1, 1));
  tracker.note_telemetry(readiness(2, 1));
  tracker.note_truth(truth_of(2));
  EXPECT_TRUE(tracker.fleet_up());
  tracker.note_truth(truth_of(2, false));
  EXPECT_TRUE(tracker.fleet_up());
}

}  // namespace
}  // namespace flotilla::gateway
