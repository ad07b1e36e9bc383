// Tests of the gateway's status formats (gateway/recording/status_report): the JSON line of the
// status channel (--status-out) and the human status line, both from one StatusReport; and of
// the gateway's slice of a scenario (common/config/gateway_slice).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "common/config/gateway_slice.hpp"
#include "common/config/scenario_loader.hpp"
#include "gateway/recording/status_report.hpp"

namespace flotilla::gateway {
using nlohmann::ordered_json;

namespace {

// A running mission of 4 vessels at t = 12 s (the README's example line).
StatusReport running_report() {
  StatusReport r;
  r.t_monotonic_s = 12345.678901;
  r.state = MissionPhase::kRunning;
  r.epoch = 2;
  r.duration_s = 120.0;
  r.vessel_count = 4;
  r.mission_time_s = 12.0;
  r.min_distance_m = 3.98;
  r.max_pos_error_m = 0.012;
  r.vessels_heard = 4;
  r.vessels_up = 4;
  r.plant_up = true;
  r.modes = {1, 1, 2, 3};
  r.rejected_total = 7;
  return r;
}

TEST(GatewayStatusJson, ARunningMissionIsOneObjectOnOneLine) {
  // GIVEN a running mission; WHEN formatted for the status channel
  const std::string line = status_json_line(running_report());
  // THEN it is exactly this object (keys in the documented order), then one newline
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(ordered_json::parse(line), ordered_json::parse(
            "{\"t_monotonic_s\": 12345.678901, \"state\": \"running\", \"epoch\": 2, \"mission_time_s\": 12, "
            "\"duration_s\": 120, \"vessels\": 4, \"vessels_heard\": 4, \"vessels_up\": 4, \"plant_up\": true, "
            "\"vessels_lost\": 0, \"watchdog_tripped\": 0, \"min_distance_m\": 3.98, \"max_pos_error_m\": 0.012, "
            "\"modes\": [\"nominal\", \"nominal\", \"degraded\", \"failsafe\"], \"rejected_total\": 7}"));
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1);
}

TEST(GatewayStatusJson, WaitingHasNullsWhereNothingIsKnownYet) {
  // GIVEN the fleet coming up: no complete tick, vessel 3 not heard, the plant not up
  StatusReport r;
  r.t_monotonic_s = 5.5;
  r.state = MissionPhase::kWaiting;
  r.epoch = 1;
  r.duration_s = 60.0;
  r.vessel_count = 3;
  r.vessels_heard = 2;
  r.vessels_up = 1;
  r.modes = {0, 0, -1};
  const std::string line = status_json_line(r);
  // THEN the mission time, distance and error are null, so is vessel 3's mode
  EXPECT_EQ(ordered_json::parse(line), ordered_json::parse(
            "{\"t_monotonic_s\": 5.500000, \"state\": \"waiting\", \"epoch\": 1, \"mission_time_s\": null, "
            "\"duration_s\": 60, \"vessels\": 3, \"vessels_heard\": 2, \"vessels_up\": 1, \"plant_up\": false, "
            "\"vessels_lost\": 0, \"watchdog_tripped\": 0, \"min_distance_m\": null, \"max_pos_error_m\": null, "
            "\"modes\": [\"waiting\", \"waiting\", null], \"rejected_total\": 0}"));
}

TEST(GatewayStatusJson, ADivergedVesselGivesNullNotANumber) {
  // GIVEN a tick where a position is NaN (distance and error NaN) and a vessel lost
  StatusReport r = running_report();
  r.min_distance_m = std::numeric_limits<double>::quiet_NaN();
  r.max_pos_error_m = std::numeric_limits<double>::infinity();
  r.vessels_lost = 1;
  const std::string line = status_json_line(r);
  // THEN both are null (JSON has no NaN) and the loss is counted
  const ordered_json parsed = ordered_json::parse(line);
  EXPECT_TRUE(parsed["min_distance_m"].is_null() && parsed["max_pos_error_m"].is_null()) << line;
  EXPECT_EQ(parsed["vessels_lost"], 1) << line;
  EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  EXPECT_EQ(line.find("inf"), std::string::npos) << line;
}

TEST(GatewayStatusJson, OnlyTheLastLineCarriesTheEndAndTheExitCode) {
  // GIVEN the same report before and at the end
  StatusReport r = running_report();
  r.state = MissionPhase::kStopped;
  r.end = "completed";
  const std::string stopped = status_json_line(r);
  r.state = MissionPhase::kDone;
  r.exit_code = 0;
  const std::string done = status_json_line(r);
  // THEN the stopped line has no end, the done line ends with end and exit_code
  EXPECT_FALSE(ordered_json::parse(stopped).contains("end")) << stopped;
  EXPECT_EQ(ordered_json::parse(stopped)["state"], "stopped") << stopped;
  const ordered_json last = ordered_json::parse(done);
  std::vector<std::string> keys;
  for (const auto& item : last.items()) keys.push_back(item.key());
  ASSERT_GE(keys.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(keys.end() - 3, keys.end()),
            (std::vector<std::string>{"rejected_total", "end", "exit_code"})) << done;
  EXPECT_EQ(last["end"], "completed");
  EXPECT_EQ(last["exit_code"], 0);
  // AND a gateway that ended before its mission gives a null exit code only if none was set
  r.exit_code.reset();
  EXPECT_TRUE(ordered_json::parse(status_json_line(r))["exit_code"].is_null());
}

TEST(GatewayStatusJson, StateNames) {
  EXPECT_STREQ(mission_phase_name(MissionPhase::kStarting), "starting");
  EXPECT_STREQ(mission_phase_name(MissionPhase::kWaiting), "waiting");
  EXPECT_STREQ(mission_phase_name(MissionPhase::kRunning), "running");
  EXPECT_STREQ(mission_phase_name(MissionPhase::kStopped), "stopped");
  EXPECT_STREQ(mission_phase_name(MissionPhase::kDone), "done");
}

TEST(GatewayStatusText, TheHumanLineKeepsItsFormat) {
  // GIVEN the README's example (rejected 0), then with a lost vessel, then with no tick yet
  StatusReport r = running_report();
  r.rejected_total = 0;
  r.modes = {1, 1, 1, 1};
  EXPECT_EQ(status_text_line(r),
            "[gateway] t  12.0/120.0 s | min dist 3.98 m | max pos err 0.012 m | modes N N N N | rejected 0");
  r.wall_left_s = 108.4;  // the pace so far: 12 s simulated in 12.04 s
  EXPECT_EQ(status_text_line(r),
            "[gateway] t  12.0/120.0 s, 108 s left | min dist 3.98 m | max pos err 0.012 m | modes N N N N | rejected 0");
  r.wall_left_s.reset();
  r.vessels_lost = 2;
  r.modes = {1, 2, 3, -1};
  EXPECT_EQ(status_text_line(r),
            "[gateway] t  12.0/120.0 s | min dist 3.98 m | max pos err 0.012 m | modes N D F - | rejected 0 | LOST 2");
  r.mission_time_s.reset();
  r.vessels_lost = 0;
  r.modes = {0, 0, 0, 0};
  EXPECT_EQ(status_text_line(r),
            "[gateway] t   -.-/120.0 s | min dist - m | max pos err - m | modes W W W W | rejected 0");
}

Scenario load_config(const std::string& name, const std::vector<std::string>& overrides) {
  auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/" + name, overrides);
  if (const auto* error = std::get_if<ConfigError>(&loaded)) ADD_FAILURE() << error->message;
  return std::get<Scenario>(loaded);
}

Scenario load_paper(const std::vector<std::string>& overrides) { return load_config("paper.yaml", overrides); }

TEST(GatewaySlice, StartUpExpectsEveryVesselOrTheVesselsNearEachStart) {
  // GIVEN the paper's fleet (the global potential) THEN each vessel must hear the 3 others
  EXPECT_EQ(expected_neighbours_at_start(load_paper({})), (std::vector<int>{3, 3, 3, 3}));
  // GIVEN the 8 x 4 grid, 5 m apart, with the local potential (4 m) and a 3 m margin: a filter
  // radius of 7 m takes the grid neighbours (5 m) and not the diagonal ones (7.07 m)
  const Scenario grid = load_config("fleet32.yaml", {});
  const std::vector<int> expected = expected_neighbours_at_start(grid);
  ASSERT_EQ(expected.size(), 32u);
  EXPECT_EQ(expected[0], 2);   // a corner
  EXPECT_EQ(expected[1], 3);   // an edge
  EXPECT_EQ(expected[9], 4);   // inside
  EXPECT_EQ(expected[31], 2);  // the other corner
  // AND with fleet.neighbourhood all, every other vessel
  EXPECT_EQ(expected_neighbours_at_start(load_config("fleet32.yaml", {"fleet.neighbourhood=all"}))[0], 31);
}

TEST(GatewaySlice, CarriesTheMissionTheGatewayNeeds) {
  // GIVEN the paper's scenario with a few values changed; WHEN sliced for a lockstep gateway
  const Scenario s = load_paper({"duration_s=30", "output.sample_period_s=0.25", "fleet.domain_id=7",
                                 "fleet.startup_timeout_s=12", "fleet.fault_seed=42"});
  const GatewayConfig c = gateway_config(s, ClockMode::kLockstep);
  // THEN the slice holds the same mission, settings and checks
  EXPECT_TRUE(c.lockstep);
  EXPECT_FALSE(gateway_config(s, ClockMode::kRealtime).lockstep);
  EXPECT_EQ(c.scenario_name, s.name);
  EXPECT_EQ(c.scenario_file, s.source_path);
  EXPECT_EQ(c.duration_s, 30.0);
  EXPECT_EQ(c.sample_period_s, 0.25);
  EXPECT_EQ(c.control_rate_hz, s.firmware.control_rate_hz);
  EXPECT_EQ(c.vessel_count, 4);
  EXPECT_EQ(c.reference.speed_mps, s.reference.speed_mps);
  EXPECT_EQ(c.reference.amplitude_m, s.reference.amplitude_m);
  EXPECT_EQ(c.formation.phase_count, s.formation.phase_count);
  for (int id = 1; id <= 4; ++id) EXPECT_EQ(c.formation.offset(id, 0.0), s.formation.offset(id, 0.0)) << id;
  ASSERT_EQ(c.fleet_checks.size(), s.fleet_checks.size());
  for (std::size_t k = 0; k < c.fleet_checks.size(); ++k) EXPECT_EQ(c.fleet_checks[k].metric, s.fleet_checks[k].metric);
  EXPECT_EQ(c.fleet.domain_id, 7u);
  EXPECT_EQ(c.fleet.transport, s.fleet.transport);
  EXPECT_FALSE(c.fleet.network_namespaces);
  EXPECT_EQ(c.fleet.startup_timeout_s, 12.0);
  EXPECT_EQ(c.fleet.lockstep_timeout_ms, s.fleet.lockstep_timeout_ms);
  EXPECT_EQ(c.faults.seed, 42u);
  EXPECT_FALSE(c.faults.run_has_network_faults);
  EXPECT_TRUE(c.faults.timeline.empty());
}

TEST(GatewaySlice, KeepsOnlyTheGatewaysOwnFaults) {
  // GIVEN a timeline: loss on vessel 1 -> gateway and vessel 1 -> vessel 2 (not the gateway's
  // links), a partition gateway -> plant and gateway -> vessel 3 plus plant -> vessel 3, a kill of
  // vessel 2, a stop_gateway
  FaultTimeline t;
  FaultSpec loss;
  loss.kind = FaultKind::kLoss;
  loss.links.add(fault_endpoint_of_vessel(1), kFaultEndpointGateway);
  loss.links.add(fault_endpoint_of_vessel(1), fault_endpoint_of_vessel(2));
  FaultSpec partition;
  partition.kind = FaultKind::kPartition;
  partition.start_s = 3.0;
  partition.links.add(kFaultEndpointGateway, kFaultEndpointPlant);
  partition.links.add(kFaultEndpointGateway, fault_endpoint_of_vessel(3));
  partition.links.add(kFaultEndpointPlant, fault_endpoint_of_vessel(3));
  FaultSpec kill;
  kill.kind = FaultKind::kKillVessel;
  kill.vessel = 2;
  FaultSpec stop;
  stop.kind = FaultKind::kStopGateway;
  stop.start_s = 5.0;
  stop.end_s = 9.0;
  t.faults[t.count++] = loss;
  t.faults[t.count++] = partition;
  t.faults[t.count++] = kill;
  t.faults[t.count++] = stop;
  // WHEN sliced
  const FaultTimeline own = gateway_fault_timeline(t);
  // THEN the partition (its gateway links only) and the stop_gateway remain, in order
  ASSERT_EQ(own.count, 2u);
  EXPECT_EQ(own[0].kind, FaultKind::kPartition);
  EXPECT_EQ(own[0].start_s, 3.0);
  EXPECT_TRUE(own[0].links.contains(kFaultEndpointGateway, kFaultEndpointPlant));
  EXPECT_TRUE(own[0].links.contains(kFaultEndpointGateway, fault_endpoint_of_vessel(3)));
  EXPECT_FALSE(own[0].links.contains(kFaultEndpointPlant, fault_endpoint_of_vessel(3)));
  EXPECT_EQ(own[0].links.count(), 2u);
  EXPECT_EQ(own[1].kind, FaultKind::kStopGateway);
  EXPECT_EQ(longest_gateway_outage_s(own), longest_gateway_outage_s(t));
}

}  // namespace
}  // namespace flotilla::gateway
