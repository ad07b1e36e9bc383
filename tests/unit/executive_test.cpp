// Tests of the vessel computer's control step (firmware/executive/vessel_executive): the mode
// logic (waiting, nominal, degraded, failsafe) and its reasons, the transitions ring, the
// sample-hold and the clamped dt of the sampled-data controller, and a step that never allocates.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/rt/allocation_counter.hpp"
#include "firmware/executive/vessel_executive.hpp"

namespace flotilla {
namespace {

constexpr double kPeriodS = 0.01;
constexpr std::int64_t kPeriodNs = 10'000'000;
constexpr std::int64_t kSensorTimeoutNs = 50'000'000;
constexpr std::int64_t kNavTimeoutNs = 100'000'000;
constexpr std::int64_t kTransportDelayNs = 1'000'000;  // a fresh sample arrived this long before the step
constexpr std::int64_t kEpochNs = 1'000'000'000'000;   // the monotonic clock at seq 0
constexpr std::int32_t kOwnId = 1;
constexpr int kFleetSize = 4;
constexpr std::uint64_t kFirstSeq = 10;
// The executive and a directly stepped controller do the same arithmetic on the same input.
constexpr double kEstimateTolerance = 1e-12;  // relative to the magnitude of Theta_hat

const Vector2 kOffsets[kFleetSize] = {{3.0, 2.0}, {1.0, -2.0}, {-3.0, -2.0}, {-1.0, 2.0}};

constexpr std::uint32_t kNoMission = reason_bit(ModeReason::kNoMission);
constexpr std::uint32_t kSensorStale = reason_bit(ModeReason::kSensorStale);
constexpr std::uint32_t kNeighbourLost = reason_bit(ModeReason::kNeighbourLost);
constexpr std::uint32_t kControllerFault = reason_bit(ModeReason::kControllerFault);

std::int64_t now_at(std::uint64_t seq) { return kEpochNs + static_cast<std::int64_t>(seq) * kPeriodNs; }

ExecutiveConfig make_config() {
  ExecutiveConfig config;
  config.vessel_id = kOwnId;
  config.controller.virtual_control = VirtualControl::kBounded;
  config.control_period_s = kPeriodS;
  config.sensor_timeout_ns = kSensorTimeoutNs;
  config.nav_timeout_ns = kNavTimeoutNs;
  return config;
}

MissionSnapshot running_mission() {
  MissionSnapshot mission;
  mission.valid = true;
  mission.epoch = 1;
  mission.state = 1;  // running
  mission.vessel_count = kFleetSize;
  mission.duration_s = 120.0;
  mission.formation.vessel_count = kFleetSize;
  mission.formation.phase_count = 1;
  for (int i = 0; i < kFleetSize; ++i) mission.formation.phases[0].offsets_m[static_cast<std::size_t>(i)] = kOffsets[i];
  return mission;
}

// Own state at tick `seq`, near but off its formation slot and moving (so that tau and
// Theta_hat_dot are non-zero), received `age_ns` before the step at now_at(seq).
SensorSample sensor_at(std::uint64_t seq, std::int64_t age_ns = kTransportDelayNs) {
  SensorSample s;
  s.valid = true;
  s.mission_running = true;
  s.seq = seq;
  s.stamp_s = static_cast<double>(seq) * kPeriodS;
  s.plant_send_ns = now_at(seq) - age_ns;
  s.received_ns = now_at(seq) - age_ns;
  s.eta << kOffsets[0] + Vector2(0.5 + 0.001 * static_cast<double>(seq), -0.2), 0.05;
  s.nu << 0.1, 0.02, 0.01;
  return s;
}

// Vessels 2..4 near their slots, each received `age_ns[j]` before now_at(seq).
NeighbourSnapshot neighbours_at(std::uint64_t seq, const std::array<std::int64_t, 3>& age_ns) {
  NeighbourSnapshot snapshot;
  for (int j = 0; j < 3; ++j) {
    NeighbourSample& n = snapshot.entries[static_cast<std::size_t>(j)];
    n.vessel_id = j + 2;
    n.seq = seq;
    n.stamp_s = static_cast<double>(seq) * kPeriodS;
    n.received_ns = now_at(seq) - age_ns[static_cast<std::size_t>(j)];
    n.eta << kOffsets[j + 1] + Vector2(-0.1 * j, 0.2), 0.0;
    n.nu << 0.05, 0.0, 0.0;
  }
  snapshot.count = 3;
  return snapshot;
}

NeighbourSnapshot fresh_neighbours(std::uint64_t seq) {
  return neighbours_at(seq, {kTransportDelayNs, kTransportDelayNs, kTransportDelayNs});
}

// What the executive must hand its controller for this step (the specification, built here
// independently of the executive).
ControllerInput expected_input(const SensorSample& s, const NeighbourSnapshot& n, const MissionSnapshot& m,
                               NeighbourTable& table) {
  table.clear();
  for (int k = 0; k < n.count; ++k) {
    const NeighbourSample& e = n.entries[static_cast<std::size_t>(k)];
    table.upsert(NeighbourEntry{e.vessel_id, e.eta, e.nu, m.formation.offset(e.vessel_id, s.stamp_s), e.stamp_s});
  }
  ControllerInput input;
  input.t_s = s.stamp_s;
  input.vessel_id = kOwnId;
  input.eta = s.eta;
  input.nu = s.nu;
  input.offset_m = m.formation.offset(kOwnId, s.stamp_s);
  input.reference = reference_for_offset(evaluate_reference(m.reference, s.stamp_s), input.offset_m);
  input.neighbours = &table;
  return input;
}

bool all_finite(const Vector3& v) { return v.allFinite(); }

void expect_near_estimate(const ParameterVector& actual, const ParameterVector& expected) {
  const double scale = 1.0 + expected.cwiseAbs().maxCoeff();
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), kEstimateTolerance * scale);
}

std::vector<ModeTransitionEvent> drain(TransitionRing& ring) {
  std::vector<ModeTransitionEvent> events;
  ModeTransitionEvent e;
  while (ring.pop(e)) events.push_back(e);
  return events;
}

// ---- waiting ---------------------------------------------------------------------------------

TEST(ExecutiveWaiting, WithoutARunningMissionOrBeforeThePlantRunsNothingIsCommanded) {
  struct Case {
    const char* what;
    bool sensor_valid;
    bool plant_running;
    bool mission_valid;
    std::uint8_t mission_state;
  };
  const Case cases[] = {
      {"no mission received", true, true, false, 1},
      {"mission still waiting", true, true, true, 0},
      {"mission stopped", true, true, true, 2},
      {"no sensor sample yet", false, true, true, 1},
      {"plant not running the mission yet", true, false, true, 1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    // GIVEN a fresh executive and inputs that lack one precondition of a running mission
    ExecutiveConfig config = make_config();
    config.theta_hat_initial = ParameterVector::Constant(0.25);
    VesselExecutive executive(config);
    SensorSample sensor = sensor_at(kFirstSeq);
    sensor.valid = c.sensor_valid;
    sensor.mission_running = c.plant_running;
    MissionSnapshot mission = running_mission();
    mission.valid = c.mission_valid;
    mission.state = c.mission_state;

    // WHEN it steps
    const StepReport report = executive.step(sensor, fresh_neighbours(kFirstSeq), mission, now_at(kFirstSeq));

    // THEN it waits for the mission: no command, no adaptation, no transition (it started waiting),
    // but the neighbours it hears are reported
    EXPECT_EQ(report.mode, VesselMode::kWaiting);
    EXPECT_EQ(executive.mode(), VesselMode::kWaiting);
    EXPECT_EQ(report.mode_reasons, kNoMission);
    EXPECT_FALSE(report.publish_command);
    EXPECT_TRUE(report.tau_n.isZero(0.0));
    EXPECT_EQ(report.theta_hat, config.theta_hat_initial);
    EXPECT_EQ(executive.controller().theta_hat(), config.theta_hat_initial);
    EXPECT_EQ(report.neighbour_count, 3);
    EXPECT_TRUE(drain(executive.transitions()).empty());
  }
}

// ---- nominal ---------------------------------------------------------------------------------

TEST(ExecutiveNominal, AllNeighboursFreshGivesNominalControl) {
  // GIVEN a running mission, a fresh own sensor and three fresh neighbours
  VesselExecutive executive(make_config());
  const MissionSnapshot mission = running_mission();

  // WHEN the executive steps
  const StepReport report = executive.step(sensor_at(kFirstSeq), fresh_neighbours(kFirstSeq), mission, now_at(kFirstSeq));

  // THEN it is nominal with no reasons, commands a finite non-zero tau and uses all three neighbours
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_EQ(report.mode_reasons, 0u);
  EXPECT_TRUE(report.publish_command);
  EXPECT_TRUE(all_finite(report.tau_n));
  EXPECT_GT(report.tau_n.norm(), 0.0);
  EXPECT_EQ(report.diagnostics.faults & kFatalControllerFaults, 0u);
  EXPECT_EQ(report.diagnostics.neighbours_used, 3);
  ASSERT_EQ(report.neighbour_count, 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(report.neighbour_ids[static_cast<std::size_t>(k)], k + 2);
    EXPECT_DOUBLE_EQ(report.neighbour_age_s[static_cast<std::size_t>(k)], static_cast<double>(kTransportDelayNs) * 1e-9);
  }
  EXPECT_EQ(report.sensor_seq, kFirstSeq);
}

// ---- degraded --------------------------------------------------------------------------------

TEST(ExecutiveDegraded, AStaleNeighbourDegradesAndItsReturnRestoresNominal) {
  // GIVEN a real-time executive in nominal mode
  VesselExecutive executive(make_config());
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  ASSERT_EQ(executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq)).mode, VesselMode::kNominal);

  // WHEN vessel 4's last state is exactly nav_timeout old THEN it still counts (the bound is inclusive)
  ++seq;
  StepReport report =
      executive.step(sensor_at(seq), neighbours_at(seq, {kTransportDelayNs, kTransportDelayNs, kNavTimeoutNs}), mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_EQ(report.neighbour_count, 3);

  // WHEN it is one nanosecond older than nav_timeout
  ++seq;
  report = executive.step(sensor_at(seq), neighbours_at(seq, {kTransportDelayNs, kTransportDelayNs, kNavTimeoutNs + 1}),
                          mission, now_at(seq));

  // THEN the vessel is degraded for a lost neighbour and still controls, with vessel 4 no longer
  // a formation neighbour but kept as an obstacle (listed after the fresh ones)
  EXPECT_EQ(report.mode, VesselMode::kDegraded);
  EXPECT_EQ(report.mode_reasons, kNeighbourLost);
  EXPECT_TRUE(report.publish_command);
  EXPECT_TRUE(all_finite(report.tau_n));
  EXPECT_GT(report.tau_n.norm(), 0.0);
  ASSERT_EQ(report.neighbour_count, 2);
  ASSERT_EQ(report.obstacle_count, 1);
  EXPECT_EQ(report.neighbour_ids[0], 2);
  EXPECT_EQ(report.neighbour_ids[1], 3);
  EXPECT_EQ(report.neighbour_ids[2], 4);
  EXPECT_EQ(report.diagnostics.neighbours_used, 3);

  // WHEN vessel 4 is heard again THEN the vessel is nominal with three neighbours
  ++seq;
  report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_EQ(report.mode_reasons, 0u);
  EXPECT_EQ(report.neighbour_count, 3);
  EXPECT_EQ(report.obstacle_count, 0);
}

TEST(ExecutiveDegraded, ASilentNeighbourIsPredictedThenHeldAsAnObstacleThenForgotten) {
  // GIVEN a real-time executive (nav_timeout 100 ms, prediction 1 s, forget after 30 s)
  const ExecutiveConfig config = make_config();
  ASSERT_EQ(config.neighbour_predict_ns, 1'000'000'000);
  ASSERT_EQ(config.neighbour_forget_ns, 30'000'000'000);
  VesselExecutive executive(config);
  const MissionSnapshot mission = running_mission();
  const std::uint64_t seq = kFirstSeq;
  const NeighbourSample last = fresh_neighbours(seq).entries[2];  // vessel 4's last state
  const Vector3 eta_dot = rotation_body_to_earth(last.eta(2)) * last.nu;
  ASSERT_GT(eta_dot.head<2>().norm(), 0.0);
  const auto vessel_4 = [&](const VesselExecutive& e) -> const NeighbourEntry* {
    const NeighbourTable& table = e.neighbour_table();
    for (int k = 0; k < table.size(); ++k) {
      if (table[k].vessel_id == 4) return &table[k];
    }
    return nullptr;
  };

  // WHEN vessel 4 has been silent for 0.6 s (0.5 s into the prediction)
  constexpr std::int64_t kPredicting = kNavTimeoutNs + 500'000'000;
  StepReport report = executive.step(sensor_at(seq), neighbours_at(seq, {kTransportDelayNs, kTransportDelayNs, kPredicting}),
                                     mission, now_at(seq));
  // THEN it is an obstacle at its dead-reckoned position, still moving
  EXPECT_EQ(report.mode, VesselMode::kDegraded);
  EXPECT_EQ(report.neighbour_count, 2);
  EXPECT_EQ(report.obstacle_count, 1);
  const NeighbourEntry* obstacle = vessel_4(executive);
  ASSERT_NE(obstacle, nullptr);
  EXPECT_TRUE(obstacle->obstacle_only);
  EXPECT_LT((obstacle->eta.head<2>() - (last.eta.head<2>() + eta_dot.head<2>() * 0.6)).norm(), 1e-12);
  EXPECT_EQ(obstacle->nu, last.nu);
  EXPECT_FALSE(executive.neighbour_table()[0].obstacle_only);  // the fresh ones come first

  // WHEN it has been silent for 5 s (past the 1.1 s of prediction)
  report = executive.step(sensor_at(seq + 1), neighbours_at(seq + 1, {kTransportDelayNs, kTransportDelayNs, 5'000'000'000}),
                          mission, now_at(seq + 1));
  // THEN it is held where the prediction ended, not moving
  EXPECT_EQ(report.obstacle_count, 1);
  obstacle = vessel_4(executive);
  ASSERT_NE(obstacle, nullptr);
  EXPECT_LT((obstacle->eta.head<2>() - (last.eta.head<2>() + eta_dot.head<2>() * 1.1)).norm(), 1e-12);
  EXPECT_TRUE(obstacle->nu.isZero(0.0));

  // WHEN it has been silent for longer than neighbour_forget THEN it is dropped
  report = executive.step(sensor_at(seq + 2),
                          neighbours_at(seq + 2, {kTransportDelayNs, kTransportDelayNs, config.neighbour_forget_ns + 1}),
                          mission, now_at(seq + 2));
  EXPECT_EQ(report.neighbour_count, 2);
  EXPECT_EQ(report.obstacle_count, 0);
  EXPECT_EQ(vessel_4(executive), nullptr);
  EXPECT_EQ(report.diagnostics.neighbours_used, 2);
  EXPECT_EQ(report.mode, VesselMode::kDegraded);
}

TEST(ExecutiveDegraded, ANeighbourMissingFromTheSnapshotDegrades) {
  // GIVEN an executive whose snapshot holds only vessels 2 and 3 (lockstep: a timed-out tick)
  VesselExecutive executive(make_config());
  NeighbourSnapshot two = fresh_neighbours(kFirstSeq);
  two.count = 2;

  // WHEN it steps
  const StepReport report = executive.step(sensor_at(kFirstSeq), two, running_mission(), now_at(kFirstSeq));

  // THEN it is degraded for the lost neighbour
  EXPECT_EQ(report.mode, VesselMode::kDegraded);
  EXPECT_EQ(report.mode_reasons, kNeighbourLost);
}

TEST(ExecutiveNominal, OwnIdAndIdsOutsideTheMissionAreNotNeighbours) {
  // GIVEN a snapshot with vessels 2..4 plus our own id 1 and id 7 of a four-vessel mission
  VesselExecutive executive(make_config());
  NeighbourSnapshot snapshot = fresh_neighbours(kFirstSeq);
  snapshot.entries[3] = snapshot.entries[0];
  snapshot.entries[3].vessel_id = kOwnId;
  snapshot.entries[4] = snapshot.entries[1];
  snapshot.entries[4].vessel_id = 7;
  snapshot.count = 5;

  // WHEN the executive steps
  const StepReport report = executive.step(sensor_at(kFirstSeq), snapshot, running_mission(), now_at(kFirstSeq));

  // THEN only vessels 2..4 reach the controller and the report, and nothing is rejected there
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  ASSERT_EQ(report.neighbour_count, 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(report.neighbour_ids[static_cast<std::size_t>(k)], k + 2);
  EXPECT_EQ(report.diagnostics.neighbours_used, 3);
  EXPECT_EQ(report.diagnostics.faults & fault_bit(ControllerFault::kNeighbourRejected), 0u);
}

// ---- a limited neighbourhood (the local potential) --------------------------------------------
// Own vessel at about (3.5, 1.8); vessel 2 about 4.4 m away, vessel 4 about 4.7 m, vessel 3 about
// 7.6 m: with a 5 m table radius, 2 and 4 are within it and 3 is not.

ExecutiveConfig limited_config(double table_radius_m) {
  ExecutiveConfig config = make_config();
  config.controller.potential = PotentialSpec{PotentialKind::kLocal, false, 5.0};
  config.neighbourhood = neighbourhood_for(table_radius_m, config.controller.obstacle_radius_m, 3.0);
  return config;
}

TEST(ExecutiveNeighbourhood, ALimitedTableHoldsOnlyTheVesselsWithinItsRadiusAndTheLawGivesTheSameCommand) {
  // GIVEN a limited executive (table radius 5 m) and an unlimited one, with the same local potential
  VesselExecutive limited(limited_config(5.0));
  VesselExecutive unlimited(limited_config(0.0));
  ASSERT_FALSE(limited_config(0.0).neighbourhood.limited());
  const MissionSnapshot mission = running_mission();

  // WHEN both step on the same fresh samples of vessels 2, 3 and 4
  const StepReport a = limited.step(sensor_at(kFirstSeq), fresh_neighbours(kFirstSeq), mission, now_at(kFirstSeq));
  const StepReport b = unlimited.step(sensor_at(kFirstSeq), fresh_neighbours(kFirstSeq), mission, now_at(kFirstSeq));

  // THEN the limited table holds vessels 2 and 4, and the vessel is nominal without vessel 3
  EXPECT_EQ(a.mode, VesselMode::kNominal);
  ASSERT_EQ(a.neighbour_count, 2);
  EXPECT_EQ(a.neighbour_ids[0], 2);
  EXPECT_EQ(a.neighbour_ids[1], 4);
  EXPECT_EQ(a.diagnostics.neighbours_used, 2);
  EXPECT_EQ(b.neighbour_count, 3);
  // AND vessel 3, beyond the sensing radius, adds exactly nothing: the commands are equal to the bit
  ASSERT_GT(a.tau_n.norm(), 0.0);
  for (int axis = 0; axis < 3; ++axis) EXPECT_EQ(a.tau_n(axis), b.tau_n(axis)) << axis;
  EXPECT_EQ(a.theta_hat, b.theta_hat);
}

TEST(ExecutiveNeighbourhood, AVesselNeverHeardIsNotLostButASilentOneWithinTheRadiusIs) {
  VesselExecutive executive(limited_config(5.0));
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  // WHEN the snapshot holds only vessels 2 and 4 (the middleware does not deliver vessel 3)
  NeighbourSnapshot near = fresh_neighbours(seq);
  near.entries[1] = near.entries[2];
  near.count = 2;
  // THEN the vessel is nominal: no vessel within its radius is missing
  EXPECT_EQ(executive.step(sensor_at(seq), near, mission, now_at(seq)).mode, VesselMode::kNominal);

  // WHEN vessel 4, within the radius, falls silent
  ++seq;
  const StepReport report =
      executive.step(sensor_at(seq), neighbours_at(seq, {kTransportDelayNs, kTransportDelayNs, kNavTimeoutNs + 1}), mission,
                     now_at(seq));
  // THEN it is an obstacle and the vessel degraded for a lost neighbour
  EXPECT_EQ(report.mode, VesselMode::kDegraded);
  EXPECT_EQ(report.mode_reasons, kNeighbourLost);
  EXPECT_EQ(report.neighbour_count, 1);
  EXPECT_EQ(report.obstacle_count, 1);
  EXPECT_EQ(report.neighbour_ids[1], 4);
}

TEST(ExecutiveNeighbourhood, ASilentVesselBeyondTheRadiusIsForgottenUntilItIsHeardAgain) {
  VesselExecutive executive(limited_config(5.0));
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  // GIVEN vessel 3 silent while beyond the radius (it left the neighbourhood: no longer delivered)
  ++seq;
  const NeighbourSnapshot silent_3 = neighbours_at(seq, {kTransportDelayNs, 2 * kNavTimeoutNs, kTransportDelayNs});
  StepReport report = executive.step(sensor_at(seq), silent_3, mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_EQ(report.obstacle_count, 0);

  // WHEN this vessel then comes within the radius of vessel 3's last state, still not hearing it
  ++seq;
  SensorSample near_3 = sensor_at(seq);
  near_3.eta.head<2>() = silent_3.entries[1].eta.head<2>() + Vector2(2.5, 0.0);
  NeighbourSnapshot still_silent = silent_3;
  for (int k = 0; k < still_silent.count; ++k) still_silent.entries[static_cast<std::size_t>(k)].received_ns -= kPeriodNs;
  still_silent.entries[0].received_ns = now_at(seq) - kTransportDelayNs;
  still_silent.entries[2].received_ns = now_at(seq) - kTransportDelayNs;
  report = executive.step(near_3, still_silent, mission, now_at(seq));
  // THEN vessel 3 is not an obstacle (forgotten, not lost) and the vessel stays nominal
  EXPECT_EQ(report.obstacle_count, 0);
  EXPECT_EQ(report.mode, VesselMode::kNominal);

  // WHEN vessel 3 is heard again there THEN it is a neighbour at once
  ++seq;
  NeighbourSnapshot heard = fresh_neighbours(seq);
  report = executive.step(near_3, heard, mission, now_at(seq));
  EXPECT_EQ(report.obstacle_count, 0);
  bool has_3 = false;
  for (int k = 0; k < report.neighbour_count; ++k) has_3 = has_3 || report.neighbour_ids[static_cast<std::size_t>(k)] == 3;
  EXPECT_TRUE(has_3);
}

TEST(ExecutiveNeighbourhood, BeforeTheMissionTheTableShowsEveryVesselWithinTheFilterRadius) {
  // GIVEN a limited executive (table 5 m, margin 3 m: filter radius 8 m) and no running mission
  VesselExecutive executive(limited_config(5.0));
  MissionSnapshot waiting = running_mission();
  waiting.state = 0;
  // WHEN it steps THEN its table holds vessel 3 too (7.6 m): the gateway's start-up check counts it
  const StepReport report = executive.step(sensor_at(kFirstSeq), fresh_neighbours(kFirstSeq), waiting, now_at(kFirstSeq));
  EXPECT_EQ(report.mode, VesselMode::kWaiting);
  EXPECT_EQ(report.neighbour_count, 3);
}

// ---- failsafe: stale own sensor ----------------------------------------------------------------

TEST(ExecutiveFailsafe, AStaleOwnSensorZeroesThrustAndAFreshOneRestoresNominal) {
  // GIVEN a real-time executive in nominal mode
  VesselExecutive executive(make_config());
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  ASSERT_EQ(executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq)).mode, VesselMode::kNominal);

  // WHEN the own sensor sample is exactly sensor_timeout old THEN it is still fresh
  ++seq;
  StepReport report = executive.step(sensor_at(seq, kSensorTimeoutNs), fresh_neighbours(seq), mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  const ParameterVector theta_before = executive.controller().theta_hat();

  // WHEN it is one nanosecond older than sensor_timeout
  ++seq;
  report = executive.step(sensor_at(seq, kSensorTimeoutNs + 1), fresh_neighbours(seq), mission, now_at(seq));

  // THEN failsafe: a zero command is published, the estimate is not integrated
  EXPECT_EQ(report.mode, VesselMode::kFailsafe);
  EXPECT_EQ(report.mode_reasons, kSensorStale);
  EXPECT_TRUE(report.publish_command);
  EXPECT_TRUE(report.tau_n.isZero(0.0));
  EXPECT_EQ(executive.controller().theta_hat(), theta_before);

  // WHEN a fresh sample arrives THEN nominal control resumes
  ++seq;
  report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_EQ(report.mode_reasons, 0u);
  EXPECT_GT(report.tau_n.norm(), 0.0);
  EXPECT_NE(executive.controller().theta_hat(), theta_before);
}

TEST(ExecutiveFailsafe, HoldLastCommandHoldsTheLastNominalCommandForItsBoundThenZeroes) {
  // GIVEN a real-time executive configured to hold the last command for 100 ms of staleness
  ExecutiveConfig config = make_config();
  config.hold_last_command = true;
  config.hold_last_command_ns = 100'000'000;
  VesselExecutive executive(config);
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  const StepReport nominal = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  ASSERT_EQ(nominal.mode, VesselMode::kNominal);
  ASSERT_GT(nominal.tau_n.norm(), 0.0);
  const ParameterVector theta_before = executive.controller().theta_hat();

  // WHEN the own sensor goes stale THEN failsafe, with the last nominal command held, no integration
  for (const std::int64_t age : {kSensorTimeoutNs + 1, kSensorTimeoutNs + config.hold_last_command_ns}) {
    ++seq;
    const StepReport held = executive.step(sensor_at(seq, age), fresh_neighbours(seq), mission, now_at(seq));
    EXPECT_EQ(held.mode, VesselMode::kFailsafe);
    EXPECT_EQ(held.mode_reasons, kSensorStale);
    EXPECT_TRUE(held.publish_command);
    EXPECT_EQ(held.tau_n, nominal.tau_n);
    EXPECT_EQ(executive.controller().theta_hat(), theta_before);
  }
  // WHEN it has been stale for longer than the bound THEN zero thrust
  ++seq;
  StepReport report = executive.step(sensor_at(seq, kSensorTimeoutNs + config.hold_last_command_ns + 1), fresh_neighbours(seq),
                                     mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kFailsafe);
  EXPECT_TRUE(report.tau_n.isZero(0.0));
  // WHEN a fresh sample arrives THEN nominal control resumes
  ++seq;
  report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_GT(report.tau_n.norm(), 0.0);
}

TEST(ExecutiveFailsafe, LockstepAgesSamplesInMissionTime) {
  // GIVEN a lockstep step at mission time 1 s (lockstep's clock is the tick's mission time; the
  // comms stamp each sample with the mission time it reached the vessel)
  const std::int64_t now_ns = 1'000'000'000;
  SensorSample fresh_sensor = sensor_at(kFirstSeq);
  fresh_sensor.received_ns = now_ns;
  SensorSample old_sensor = fresh_sensor;
  old_sensor.received_ns = 0;  // the plant's samples lost for 1 s (a dropout)
  NeighbourSnapshot fresh = fresh_neighbours(kFirstSeq);
  for (NeighbourSample& n : fresh.entries) n.received_ns = now_ns - 10'000'000;  // one period old
  NeighbourSnapshot silent = fresh_neighbours(kFirstSeq);
  for (NeighbourSample& n : silent.entries) n.received_ns = 0;  // last heard 1 s ago (a partition)
  VesselExecutive nominal(make_config());
  VesselExecutive partitioned(make_config());
  VesselExecutive blind(make_config());

  // WHEN they step
  const StepReport a = nominal.step(fresh_sensor, fresh, running_mission(), now_ns);
  const StepReport b = partitioned.step(fresh_sensor, silent, running_mission(), now_ns);
  const StepReport c = blind.step(old_sensor, fresh, running_mission(), now_ns);

  // THEN fresh samples are nominal; neighbours unheard for 1 s of mission time degrade it and stay
  // as obstacles; its own sample 1 s old puts it in failsafe with zero thrust, as in real time
  EXPECT_EQ(a.mode, VesselMode::kNominal);
  EXPECT_EQ(a.neighbour_count, 3);
  EXPECT_GT(a.tau_n.norm(), 0.0);
  EXPECT_EQ(b.mode, VesselMode::kDegraded);
  EXPECT_EQ(b.mode_reasons, kNeighbourLost);
  EXPECT_EQ(b.neighbour_count, 0);
  EXPECT_EQ(b.obstacle_count, 3);
  EXPECT_EQ(c.mode, VesselMode::kFailsafe);
  EXPECT_EQ(c.mode_reasons, kSensorStale);
  EXPECT_EQ(c.tau_n.norm(), 0.0);
}

TEST(ExecutiveFailsafe, ALockstepTickOnAnOlderSampleAnswersTheTick) {
  // GIVEN tick 12 run on the sample of tick 10 (the two since lost on the plant's link)
  SensorSample sensor = sensor_at(10);
  sensor.tick = 12;
  sensor.received_ns = 100'000'000;
  VesselExecutive executive(make_config());
  const StepReport report = executive.step(sensor, fresh_neighbours(10), running_mission(), 120'000'000);
  // THEN the report answers tick 12, stamped with its mission time, from the state of tick 10
  EXPECT_EQ(report.sensor_seq, 12u);
  EXPECT_NEAR(report.stamp_s, sensor.stamp_s + 0.02, 1e-12);
  EXPECT_EQ(report.eta, sensor.eta);
}

// ---- failsafe: fatal controller fault ----------------------------------------------------------

TEST(ExecutiveFailsafe, AFatalControllerFaultZeroesThrustWithoutNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* what;
    Pose eta_delta;
    BodyVelocity nu_delta;
  };
  const Case cases[] = {
      {"NaN position", Pose(nan, 0.0, 0.0), BodyVelocity::Zero()},
      {"NaN heading", Pose(0.0, 0.0, nan), BodyVelocity::Zero()},
      {"infinite yaw rate", Pose::Zero(), BodyVelocity(0.0, 0.0, inf)},
      {"impossible speed", Pose::Zero(), BodyVelocity(500.0, 0.0, 0.0)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    // GIVEN a nominal executive
    VesselExecutive executive(make_config());
    const MissionSnapshot mission = running_mission();
    std::uint64_t seq = kFirstSeq;
    ASSERT_EQ(executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq)).mode, VesselMode::kNominal);
    const ParameterVector theta_before = executive.controller().theta_hat();

    // WHEN a sensor sample that the controller must refuse reaches it (validation would normally stop it)
    ++seq;
    SensorSample bad = sensor_at(seq);
    bad.eta += c.eta_delta;
    bad.nu += c.nu_delta;
    StepReport report = executive.step(bad, fresh_neighbours(seq), mission, now_at(seq));

    // THEN failsafe for a controller fault: zero thrust, finite report, estimate held
    EXPECT_EQ(report.mode, VesselMode::kFailsafe);
    EXPECT_EQ(report.mode_reasons, kControllerFault);
    EXPECT_NE(report.diagnostics.faults & fault_bit(ControllerFault::kOwnStateInvalid), 0u);
    EXPECT_TRUE(report.publish_command);
    EXPECT_TRUE(report.tau_n.isZero(0.0));
    EXPECT_TRUE(report.theta_hat.allFinite());
    EXPECT_EQ(executive.controller().theta_hat(), theta_before);

    // WHEN the same bad sample is seen again THEN the held result is still failsafe
    report = executive.step(bad, fresh_neighbours(seq), mission, now_at(seq) + kPeriodNs);
    EXPECT_EQ(report.mode, VesselMode::kFailsafe);
    EXPECT_TRUE(report.tau_n.isZero(0.0));

    // WHEN a good sample follows THEN nominal control resumes
    ++seq;
    report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
    EXPECT_EQ(report.mode, VesselMode::kNominal);
    EXPECT_GT(report.tau_n.norm(), 0.0);
    EXPECT_TRUE(executive.controller().theta_hat().allFinite());
  }
}

// ---- the sampled-data step ---------------------------------------------------------------------

TEST(ExecutiveSampling, TheSameSensorSampleTwiceHoldsTauAndDoesNotIntegrateAgain) {
  // GIVEN an executive that has stepped on sample kFirstSeq
  VesselExecutive executive(make_config());
  const MissionSnapshot mission = running_mission();
  const StepReport first = executive.step(sensor_at(kFirstSeq), fresh_neighbours(kFirstSeq), mission, now_at(kFirstSeq));
  const ParameterVector theta_after_first = executive.controller().theta_hat();
  ASSERT_GT(first.tau_n.norm(), 0.0);

  // WHEN the next cycle finds no newer sample (same seq, neighbours moved on)
  NeighbourSnapshot moved = fresh_neighbours(kFirstSeq + 1);
  for (NeighbourSample& n : moved.entries) n.eta(0) += 0.3;
  const StepReport held = executive.step(sensor_at(kFirstSeq), moved, mission, now_at(kFirstSeq) + kPeriodNs / 2);

  // THEN the command is held exactly and Theta_hat is not integrated a second time
  EXPECT_EQ(held.mode, VesselMode::kNominal);
  EXPECT_TRUE(held.publish_command);
  EXPECT_EQ(held.tau_n, first.tau_n);
  EXPECT_EQ(held.diagnostics.sigma, first.diagnostics.sigma);
  EXPECT_EQ(executive.controller().theta_hat(), theta_after_first);
  EXPECT_EQ(held.theta_hat, theta_after_first);

  // WHEN a new sample arrives THEN the controller steps again
  const StepReport next = executive.step(sensor_at(kFirstSeq + 1), moved, mission, now_at(kFirstSeq + 1));
  EXPECT_NE(next.tau_n, first.tau_n);
  EXPECT_NE(executive.controller().theta_hat(), theta_after_first);
}

struct DtCase {
  std::uint64_t seq_gap;
  double expected_periods;
};

class ExecutiveDt : public ::testing::TestWithParam<DtCase> {};

TEST_P(ExecutiveDt, DtIsTheSeqDifferenceClampedToOneToFivePeriods) {
  const DtCase c = GetParam();
  // GIVEN an executive and a directly stepped SampledFormationController with the same config
  const ExecutiveConfig config = make_config();
  VesselExecutive executive(config);
  SampledFormationController reference(config.controller, config.theta_hat_initial);
  const MissionSnapshot mission = running_mission();
  NeighbourTable table;

  // WHEN the first sample is stepped THEN dt is one period, whatever its seq
  const SensorSample first = sensor_at(kFirstSeq);
  executive.step(first, fresh_neighbours(kFirstSeq), mission, now_at(kFirstSeq));
  reference.step(expected_input(first, fresh_neighbours(kFirstSeq), mission, table), kPeriodS);
  expect_near_estimate(executive.controller().theta_hat(), reference.theta_hat());

  // WHEN the next sample comes seq_gap ticks later
  const std::uint64_t seq = kFirstSeq + c.seq_gap;
  const SensorSample next = sensor_at(seq);
  const ControllerInput input = expected_input(next, fresh_neighbours(seq), mission, table);
  const ParameterVector theta_before = executive.controller().theta_hat();
  const ParameterVector theta_hat_dot = reference.law().compute(input, theta_before).theta_hat_dot;
  ASSERT_GT(theta_hat_dot.cwiseAbs().maxCoeff(), 0.0) << "the check below needs a moving estimate";
  executive.step(next, fresh_neighbours(seq), mission, now_at(seq));
  reference.step(input, c.expected_periods * kPeriodS);

  // THEN Theta_hat moved by dt * Theta_hat_dot with dt = clamp(gap, 1, 5) periods, as the controller does
  const double dt_s = c.expected_periods * kPeriodS;
  expect_near_estimate(executive.controller().theta_hat() - theta_before, dt_s * theta_hat_dot);
  expect_near_estimate(executive.controller().theta_hat(), reference.theta_hat());
}

INSTANTIATE_TEST_SUITE_P(Gaps, ExecutiveDt,
                         ::testing::Values(DtCase{1, 1.0}, DtCase{2, 2.0}, DtCase{5, 5.0}, DtCase{6, 5.0},
                                           DtCase{1000, 5.0}),
                         [](const ::testing::TestParamInfo<DtCase>& gap_info) {
                           return "gap" + std::to_string(gap_info.param.seq_gap);
                         });

// ---- the transitions ring ----------------------------------------------------------------------

TEST(ExecutiveTransitions, EveryModeChangeIsRecordedInOrderWithItsReasons) {
  // GIVEN a real-time executive
  VesselExecutive executive(make_config());
  MissionSnapshot mission = running_mission();
  const std::array<std::int64_t, 3> vessel4_lost{kTransportDelayNs, kTransportDelayNs, kNavTimeoutNs + 1};

  // WHEN it goes nominal, stays nominal, degrades, fails safe, recovers, and the mission stops
  executive.step(sensor_at(10), fresh_neighbours(10), mission, now_at(10));
  executive.step(sensor_at(11), fresh_neighbours(11), mission, now_at(11));
  executive.step(sensor_at(12), neighbours_at(12, vessel4_lost), mission, now_at(12));
  executive.step(sensor_at(13, kSensorTimeoutNs + 1), neighbours_at(13, vessel4_lost), mission, now_at(13));
  executive.step(sensor_at(14), fresh_neighbours(14), mission, now_at(14));
  mission.state = 2;  // stopped
  const StepReport last = executive.step(sensor_at(15), fresh_neighbours(15), mission, now_at(15));

  // THEN the ring holds exactly the five changes, oldest first, each with the new mode's reasons
  // and the vessel's clock at the step that made it: the sample's stamp plus its age at the step
  EXPECT_EQ(last.mode, VesselMode::kWaiting);
  const std::vector<ModeTransitionEvent> events = drain(executive.transitions());
  struct Expected {
    double stamp_s;
    VesselMode from, to;
    std::uint32_t reasons;
  };
  const double fresh_age_s = static_cast<double>(kTransportDelayNs) * 1e-9;
  const double stale_age_s = static_cast<double>(kSensorTimeoutNs + 1) * 1e-9;
  const Expected expected[] = {
      {0.10 + fresh_age_s, VesselMode::kWaiting, VesselMode::kNominal, 0u},
      {0.12 + fresh_age_s, VesselMode::kNominal, VesselMode::kDegraded, kNeighbourLost},
      {0.13 + stale_age_s, VesselMode::kDegraded, VesselMode::kFailsafe, kSensorStale | kNeighbourLost},
      {0.14 + fresh_age_s, VesselMode::kFailsafe, VesselMode::kNominal, 0u},
      {0.15 + fresh_age_s, VesselMode::kNominal, VesselMode::kWaiting, kNoMission},
  };
  ASSERT_EQ(events.size(), std::size(expected));
  for (std::size_t k = 0; k < events.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_DOUBLE_EQ(events[k].stamp_s, expected[k].stamp_s);
    EXPECT_EQ(events[k].from, expected[k].from);
    EXPECT_EQ(events[k].to, expected[k].to);
    EXPECT_EQ(events[k].reasons, expected[k].reasons);
  }
  EXPECT_EQ(executive.transitions().dropped(), 0u);
}

TEST(ExecutiveTransitions, AFailsafeOnASilentSensorIsStampedWhenTheVesselDecidedIt) {
  // GIVEN a nominal executive whose own sensor goes silent after the sample of tick 100 (1.00 s)
  VesselExecutive executive(make_config());
  const MissionSnapshot mission = running_mission();
  executive.step(sensor_at(100), fresh_neighbours(100), mission, now_at(100));
  drain(executive.transitions());
  const SensorSample last = sensor_at(100);

  // WHEN the control loop keeps stepping on that last sample, one period after another
  std::uint64_t failsafe_step = 0;
  for (std::uint64_t k = 101; k <= 120 && failsafe_step == 0; ++k) {
    if (executive.step(last, fresh_neighbours(k), mission, now_at(k)).mode == VesselMode::kFailsafe) failsafe_step = k;
  }

  // THEN it fails safe once the sample is older than the sensor timeout, and the transition is
  // stamped with the vessel's clock at that step (the sample's stamp plus its age), not with the
  // last sample's own time: the detection latency it gives can be told apart from zero
  const std::int64_t age_ns = now_at(failsafe_step) - last.received_ns;
  ASSERT_GT(age_ns, kSensorTimeoutNs);
  ASSERT_LE(age_ns, kSensorTimeoutNs + kPeriodNs);
  const std::vector<ModeTransitionEvent> events = drain(executive.transitions());
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].to, VesselMode::kFailsafe);
  EXPECT_DOUBLE_EQ(events[0].stamp_s, last.stamp_s + static_cast<double>(age_ns) * 1e-9);
  EXPECT_GT(events[0].stamp_s - last.stamp_s, static_cast<double>(kSensorTimeoutNs) * 1e-9);
}

// ---- no heap -----------------------------------------------------------------------------------

constexpr int kAllocationSteps = 10000;

TEST(ExecutiveNoHeap, TheCounterCatchesADeliberateAllocationInThisBinary) {
  // GIVEN counting armed WHEN the test allocates THEN each allocation is counted
  // (a volatile sink keeps the compiler from eliding them)
  static void* volatile sink = nullptr;
  rt::ScopedAllocationCount scope;
  auto owned = std::make_unique<double>(1.0);
  sink = owned.get();
  std::vector<int> grown(16);
  sink = grown.data();
  sink = std::malloc(64);
  std::free(sink);
  EXPECT_EQ(scope.counts().allocations, 3u);
  EXPECT_GE(scope.counts().frees, 1u);
}

TEST(ExecutiveNoHeap, TenThousandStepsWithThreeNeighboursAllocateNothing) {
  // GIVEN an executive with the firmware's hysteresis, saturation, anti-windup and re-entry, and
  // its inputs, set up before counting starts
  ExecutiveConfig config = make_config();
  config.sensor_recovery_ns = 50'000'000;
  config.nav_recovery_ns = 100'000'000;
  config.controller.output_limits = ActuatorLimits{true, Vector3(20.0, 20.0, 5.0), Vector3::Zero()};
  config.controller.adaptation = AdaptationSpec{120.0, true};
  config.controller.reentry = ReentrySpec{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};
  VesselExecutive executive(config);
  const MissionSnapshot mission = running_mission();
  SensorSample sensor = sensor_at(kFirstSeq);
  NeighbourSnapshot neighbours = fresh_neighbours(kFirstSeq);
  const std::array<std::int64_t, 3> vessel4_lost{kTransportDelayNs, kTransportDelayNs, kNavTimeoutNs + 1};

  // WHEN 10,000 steps run while allocations are counted, through every mode and the hold path
  Eigen::internal::set_is_malloc_allowed(false);
  rt::ScopedAllocationCount scope;
  double checksum = 0.0;
  int nominal_steps = 0;
  for (int k = 0; k < kAllocationSteps; ++k) {
    const std::uint64_t seq = kFirstSeq + static_cast<std::uint64_t>(k / 2 * 2);  // every seq twice: hold
    const int phase = (k / 100) % 4;  // nominal, degraded, sensor stale, nominal
    sensor.seq = seq;
    sensor.stamp_s = static_cast<double>(seq) * kPeriodS;
    sensor.received_ns = now_at(seq) - (phase == 2 ? kSensorTimeoutNs + 1 : kTransportDelayNs);
    sensor.eta(0) = kOffsets[0](0) + 0.5 * std::cos(0.01 * k);
    for (int j = 0; j < 3; ++j) {
      NeighbourSample& n = neighbours.entries[static_cast<std::size_t>(j)];
      n.seq = seq;
      n.stamp_s = sensor.stamp_s;
      n.received_ns = now_at(seq) - (phase == 1 ? vessel4_lost[static_cast<std::size_t>(j)] : kTransportDelayNs);
    }
    const StepReport report = executive.step(sensor, neighbours, mission, now_at(seq));
    checksum += report.tau_n.sum();
    if (report.mode == VesselMode::kNominal) ++nominal_steps;
  }
  const rt::AllocationCounts counts = scope.counts();
  Eigen::internal::set_is_malloc_allowed(true);

  // THEN nothing was allocated or freed, and the loop really controlled
  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_EQ(counts.frees, 0u);
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_NE(checksum, 0.0);
  EXPECT_GT(nominal_steps, 0);
  EXPECT_GT(executive.controller().reentries(), 1u);  // the failsafe phases ended in re-entries
  EXPECT_GT(executive.transitions().dropped() + drain(executive.transitions()).size(), 0u);
}

// ---- hysteresis, re-entry, checkpoint age ------------------------------------------------------

constexpr std::uint32_t kRecovering = reason_bit(ModeReason::kRecovering);

ExecutiveConfig surviving_config() {
  ExecutiveConfig config = make_config();
  config.sensor_recovery_ns = 200'000'000;  // 20 ticks
  config.nav_recovery_ns = 500'000'000;     // 50 ticks
  config.controller.reentry = ReentrySpec{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};
  return config;
}

TEST(ExecutiveHysteresis, FailsafeIsLeftOnlyOnceTheSensorHasBeenFreshForTheRecoveryTime) {
  VesselExecutive executive(surviving_config());
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  EXPECT_EQ(executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq)).mode, VesselMode::kNominal);
  // WHEN one own sample is stale (entered at once: detection as before)
  ++seq;
  StepReport report = executive.step(sensor_at(seq, kSensorTimeoutNs + 1), fresh_neighbours(seq), mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kFailsafe);
  EXPECT_EQ(report.mode_reasons, kSensorStale);
  // THEN fresh samples keep it in failsafe, zero thrust, for 200 ms, reason "recovering"
  for (int k = 0; k < 19; ++k) {
    ++seq;
    report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
    ASSERT_EQ(report.mode, VesselMode::kFailsafe) << k;
    EXPECT_EQ(report.mode_reasons, kRecovering);
    EXPECT_TRUE(report.tau_n.isZero(0.0));
  }
  // AND a stale sample within the recovery starts it again
  ++seq;
  report = executive.step(sensor_at(seq, kSensorTimeoutNs + 1), fresh_neighbours(seq), mission, now_at(seq));
  EXPECT_EQ(report.mode_reasons, kSensorStale);
  int steps_to_nominal = 0;
  do {
    ++seq;
    ++steps_to_nominal;
    report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  } while (report.mode == VesselMode::kFailsafe && steps_to_nominal < 100);
  EXPECT_EQ(steps_to_nominal, 21);  // 200 ms of fresh samples after the first fresh one
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  // AND the law re-entered from where the vessel was: one ramp for the start, one for each return
  EXPECT_EQ(report.reentries, 2u);
  EXPECT_LT(report.diagnostics.psi.norm(), 1e-12);
  // AND the transitions were four: waiting->nominal->failsafe->nominal (the relapse inside is none)
  EXPECT_EQ(drain(executive.transitions()).size(), 3u);
}

TEST(ExecutiveHysteresis, ALostNeighbourHeardAgainStaysAnObstacleUntilItHasBeenFreshForTheRecoveryTime) {
  VesselExecutive executive(surviving_config());
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  ++seq;
  StepReport report =
      executive.step(sensor_at(seq), neighbours_at(seq, {kTransportDelayNs, kTransportDelayNs, kNavTimeoutNs + 1}), mission,
                     now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kDegraded);
  // WHEN vessel 4 is heard again THEN it stays an obstacle and the vessel degraded for 500 ms
  for (int k = 0; k < 50; ++k) {
    ++seq;
    report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
    ASSERT_EQ(report.mode, VesselMode::kDegraded) << k;
    EXPECT_EQ(report.neighbour_count, 2);
    EXPECT_EQ(report.obstacle_count, 1);
    EXPECT_EQ(report.neighbour_ids[2], 4);
    // heard again: its fresh state is used as is, not predicted
    EXPECT_EQ(executive.neighbour_table()[2].eta, fresh_neighbours(seq).entries[2].eta);
  }
  ++seq;
  report = executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_EQ(report.neighbour_count, 3);
}

TEST(ExecutiveReentry, TheCommandIsNeverNonFiniteAndAGapRestartsTheLawFromWhereTheVesselIs) {
  // GIVEN two executives, with and without the re-entry ramp, through the same 3 s sensor loss
  // after which the vessel is 2 m further off
  ExecutiveConfig plain_config = surviving_config();
  plain_config.controller.reentry.enabled = false;
  VesselExecutive executive(surviving_config());
  VesselExecutive plain(plain_config);
  const MissionSnapshot mission = running_mission();
  std::uint64_t seq = kFirstSeq;
  for (int k = 0; k < 5; ++k, ++seq) {
    executive.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
    plain.step(sensor_at(seq), fresh_neighbours(seq), mission, now_at(seq));
  }
  for (int k = 0; k < 300; ++k, ++seq) {
    executive.step(sensor_at(seq, kSensorTimeoutNs + 1), fresh_neighbours(seq), mission, now_at(seq));
    plain.step(sensor_at(seq, kSensorTimeoutNs + 1), fresh_neighbours(seq), mission, now_at(seq));
  }
  const ParameterVector before = executive.controller().theta_hat();
  StepReport report, plain_report;
  do {
    SensorSample back = sensor_at(seq);
    back.eta(0) += 2.0;
    report = executive.step(back, fresh_neighbours(seq), mission, now_at(seq));
    plain_report = plain.step(back, fresh_neighbours(seq), mission, now_at(seq));
    EXPECT_TRUE(report.tau_n.allFinite());
    ++seq;
  } while (report.mode == VesselMode::kFailsafe && seq < 1000);
  // THEN at its first step back it flies from zero error on a shaped reference: a command far
  // below the plain restart's, and the estimate moved by one period's small adaptation, not the gap's
  EXPECT_EQ(report.mode, VesselMode::kNominal);
  EXPECT_EQ(report.reentries, 2u);
  EXPECT_GT(report.diagnostics.reentry_left_s, 1.0);
  EXPECT_LT(report.diagnostics.psi.norm(), 1e-12);
  EXPECT_LT(report.tau_n.norm() * 10.0, plain_report.tau_n.norm());
  EXPECT_LT((executive.controller().theta_hat() - before).norm(), 1e-3);
}

TEST(ExecutiveCheckpoint, AStaleCheckpointIsNotTrustedAndAFreshOneIs) {
  for (const double age_s : {5.0, 45.0}) {
    SCOPED_TRACE(age_s);
    ExecutiveConfig config = surviving_config();
    config.checkpoint_valid = true;
    config.checkpoint_theta_hat = ParameterVector::Constant(0.5);
    const double first_step_s = static_cast<double>(kFirstSeq) * kPeriodS;
    config.checkpoint_stamp_s = first_step_s - age_s;
    VesselExecutive executive(config);
    EXPECT_EQ(executive.checkpoint_use(), CheckpointUse::kPending);
    executive.step(sensor_at(kFirstSeq), fresh_neighbours(kFirstSeq), running_mission(), now_at(kFirstSeq));
    EXPECT_NEAR(executive.checkpoint_age_s(), age_s, 1e-9);
    if (age_s <= config.checkpoint_max_age_s) {
      EXPECT_EQ(executive.checkpoint_use(), CheckpointUse::kUsed);
      EXPECT_NEAR(executive.controller().theta_hat()(0), 0.5, 0.05);  // one step of adaptation from it
    } else {
      EXPECT_EQ(executive.checkpoint_use(), CheckpointUse::kTooOld);
      EXPECT_LT(executive.controller().theta_hat().cwiseAbs().maxCoeff(), 0.05);  // from the scenario's zero
    }
  }
}

}  // namespace
}  // namespace flotilla
