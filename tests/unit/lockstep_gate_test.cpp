// Tests of LockstepGate (harness/lockstep_gate.hpp), the lockstep tick gate of one vessel: a tick
// waits for every neighbour's NavState of the previous tick, even one delivered after a newer one;
// a newer NavState stands in for one a neighbour never sent (its tick overtaken) only at the
// timeout; an overtaken tick is counted, and the wait runs out
// at the timeout the gate was given; with a limited neighbourhood, a tick waits only for the
// vessels recently heard within the gate radius.
#include <gtest/gtest.h>

#include "flotilla.h"
#include "harness/lockstep_gate.hpp"

namespace flotilla {
namespace {

constexpr std::int64_t kPeriodNs = 10'000'000;
constexpr std::int64_t kTimeoutNs = 2'500'000'000;
constexpr std::int64_t kSecondNs = 1'000'000'000;

MissionSnapshot running_mission(int vessels) {
  MissionSnapshot m;
  m.valid = true;
  m.state = msg::kMissionRunning;
  m.vessel_count = vessels;
  m.duration_s = 10.0;
  return m;
}

SensorSample sensor(std::uint64_t seq) {
  SensorSample s;
  s.valid = true;
  s.mission_running = true;
  s.seq = seq;
  s.stamp_s = static_cast<double>(seq) * 0.01;
  s.received_ns = static_cast<std::int64_t>(seq) * kPeriodNs;
  return s;
}

NeighbourSample nav(std::int32_t id, std::uint64_t seq) {
  NeighbourSample n;
  n.vessel_id = id;
  n.seq = seq;
  n.stamp_s = static_cast<double>(seq) * 0.01;
  n.received_ns = static_cast<std::int64_t>(seq) * kPeriodNs;  // as the harness stamps it in lockstep
  return n;
}

class LockstepGateTest : public ::testing::Test {
 protected:
  LockstepGate gate{1, kPeriodNs, kTimeoutNs, nullptr};
  MissionSnapshot mission = running_mission(3);
  SensorSample out_sensor;
  NeighbourSnapshot out_neighbours;

  bool release(std::int64_t now_ns) { return gate.release(mission, now_ns, out_sensor, out_neighbours); }
};

TEST_F(LockstepGateTest, TickWaitsForEveryNeighboursPreviousNavState) {
  gate.on_sensor(sensor(5), true, 0);
  gate.on_neighbour(nav(2, 4));
  EXPECT_FALSE(release(kSecondNs));  // vessel 3's NavState 4 is missing
  gate.on_neighbour(nav(3, 4));
  ASSERT_TRUE(release(kSecondNs));
  EXPECT_EQ(out_sensor.seq, 5u);
  EXPECT_EQ(out_neighbours.count, 2);
  EXPECT_EQ(gate.timeouts(), 0u);
  EXPECT_FALSE(release(kSecondNs)) << "a tick is released once";
}

TEST_F(LockstepGateTest, ANewerNavStateStandsInForOneANeighbourNeverSentAtTheTimeout) {
  gate.on_sensor(sensor(5), true, 0);
  gate.on_neighbour(nav(2, 4));
  gate.on_neighbour(nav(3, 3));
  gate.on_neighbour(nav(3, 5));  // vessel 3 skipped tick 4 (overtaken there), or its 4 is still on the way
  EXPECT_FALSE(release(kTimeoutNs - 1)) << "NavState 4 may still come: a newer one does not stand in before the timeout";
  ASSERT_TRUE(release(kTimeoutNs));
  EXPECT_EQ(gate.timeouts(), 1u);
  ASSERT_EQ(out_neighbours.count, 2);
  // The control law still sees only what had arrived by the tick: vessel 3's NavState 3.
  EXPECT_EQ(out_neighbours.entries[1].vessel_id, 3);
  EXPECT_EQ(out_neighbours.entries[1].seq, 3u);
}

TEST_F(LockstepGateTest, ANavStateDeliveredAfterANewerOneIsWaitedForAndUsed) {
  gate.on_sensor(sensor(5), true, 0);
  gate.on_neighbour(nav(2, 4));
  gate.on_neighbour(nav(3, 3));
  gate.on_neighbour(nav(3, 5));
  EXPECT_FALSE(release(kSecondNs));
  gate.on_neighbour(nav(3, 4));  // delivered out of order
  ASSERT_TRUE(release(kSecondNs));
  EXPECT_EQ(gate.timeouts(), 0u);
  ASSERT_EQ(out_neighbours.count, 2);
  EXPECT_EQ(out_neighbours.entries[1].seq, 4u) << "the tick uses the NavState the offline run uses";
}

TEST_F(LockstepGateTest, ATickOvertakenByTheNextSensorStateIsCounted) {
  gate.on_sensor(sensor(5), true, 0);
  gate.on_neighbour(nav(2, 4));
  EXPECT_FALSE(release(kSecondNs));
  gate.on_sensor(sensor(6), true, 2 * kSecondNs);  // the plant gave up on tick 5
  EXPECT_EQ(gate.overtaken(), 1u);
  gate.on_neighbour(nav(2, 5));
  gate.on_neighbour(nav(3, 5));
  ASSERT_TRUE(release(2 * kSecondNs));
  EXPECT_EQ(out_sensor.seq, 6u);
  EXPECT_EQ(gate.timeouts(), 0u);
}

TEST_F(LockstepGateTest, TheWaitRunsOutAtTheGivenTimeout) {
  gate.on_sensor(sensor(5), true, 0);
  gate.on_neighbour(nav(2, 4));
  EXPECT_FALSE(release(kTimeoutNs - 1));
  ASSERT_TRUE(release(kTimeoutNs));
  EXPECT_EQ(gate.timeouts(), 1u);
  EXPECT_EQ(out_neighbours.count, 1);
  EXPECT_EQ(gate.overtaken(), 0u);
}

// A limited neighbourhood (table 4 m, margin 3 m: gate radius 5.5 m), silent after 10 ticks.
NeighbourSample nav_at(std::int32_t id, std::uint64_t seq, double x_m) {
  NeighbourSample n = nav(id, seq);
  n.eta << x_m, 0.0, 0.0;
  return n;
}

TEST(LockstepGateNeighbourhood, ATickWaitsOnlyForTheVesselsRecentlyHeardWithinTheGateRadius) {
  LockstepGate gate{1, kPeriodNs, kTimeoutNs, nullptr, neighbourhood_for(4.0, 2.0, 3.0), 10};
  const MissionSnapshot mission = running_mission(5);
  SensorSample out_sensor;
  NeighbourSnapshot out_neighbours;
  gate.on_sensor(sensor(20), true, 0);  // own position (0, 0)
  gate.on_neighbour(nav_at(2, 18, 5.0));  // within 5.5 m: its NavState 19 is awaited
  gate.on_neighbour(nav_at(3, 18, 6.0));  // beyond: not awaited
  gate.on_neighbour(nav_at(4, 5, 1.0));   // within, but last heard 14 ticks before 19: silent, not awaited
  // vessel 5 never heard (the middleware never delivered it): not awaited
  EXPECT_FALSE(gate.release(mission, kSecondNs, out_sensor, out_neighbours)) << "vessel 2's NavState 19 is missing";
  gate.on_neighbour(nav_at(2, 19, 5.0));
  ASSERT_TRUE(gate.release(mission, kSecondNs, out_sensor, out_neighbours));
  EXPECT_EQ(gate.timeouts(), 0u);
  EXPECT_EQ(out_neighbours.count, 3);  // what had arrived of 2, 3 and 4 (the law's table takes those in range)
}

TEST(LockstepGateNeighbourhood, LimitedANewerNavStateStandsInAtOnce) {
  // The writer's filter may have withheld NavState 19 (on an older centre of this vessel's): it never comes.
  LockstepGate gate{1, kPeriodNs, kTimeoutNs, nullptr, neighbourhood_for(4.0, 2.0, 3.0), 10};
  const MissionSnapshot mission = running_mission(2);
  SensorSample out_sensor;
  NeighbourSnapshot out_neighbours;
  gate.on_sensor(sensor(20), true, 0);
  gate.on_neighbour(nav_at(2, 18, 5.0));
  gate.on_neighbour(nav_at(2, 20, 5.0));
  ASSERT_TRUE(gate.release(mission, kSecondNs, out_sensor, out_neighbours));
  EXPECT_EQ(gate.timeouts(), 0u);
  ASSERT_EQ(out_neighbours.count, 1);
  EXPECT_EQ(out_neighbours.entries[0].seq, 18u) << "the law sees only what had arrived by the tick";
}

TEST(LockstepGateNeighbourhood, NotLimitedEveryVesselOfTheMissionIsAwaited) {
  LockstepGate gate{1, kPeriodNs, kTimeoutNs, nullptr, Neighbourhood{}, 10};
  const MissionSnapshot mission = running_mission(3);
  SensorSample out_sensor;
  NeighbourSnapshot out_neighbours;
  gate.on_sensor(sensor(20), true, 0);
  gate.on_neighbour(nav_at(2, 19, 100.0));
  EXPECT_FALSE(gate.release(mission, kSecondNs, out_sensor, out_neighbours)) << "vessel 3, never heard, is awaited";
  ASSERT_TRUE(gate.release(mission, kTimeoutNs, out_sensor, out_neighbours));
  EXPECT_EQ(gate.timeouts(), 1u);
}

}  // namespace
}  // namespace flotilla
