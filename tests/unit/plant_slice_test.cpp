// Tests of the plant's slice of a scenario (common/config/plant_slice.hpp, plant/simulation/
// plant_config.hpp): what flotilla-plant is handed of configs/paper.yaml, and which fault entries.
#include <gtest/gtest.h>

#include <string>
#include <variant>
#include <vector>

#include "common/config/plant_slice.hpp"
#include "common/config/scenario_loader.hpp"

namespace flotilla {
namespace {

class PlantSliceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml");
    if (const ConfigError* error = std::get_if<ConfigError>(&loaded)) FAIL() << error->message;
    scenario_ = std::get<Scenario>(loaded);
    config_ = plant_config(scenario_, ClockMode::kRealtime);
  }

  Scenario scenario_;
  PlantConfig config_;  // its plant slice
};

TEST_F(PlantSliceTest, TheSliceCarriesThePlantsPartOfTheScenario) {
  // GIVEN the paper's scenario with a few fleet values changed
  Scenario s = scenario_;
  s.fleet.domain_id = 42;
  s.fleet.transport = "udp";
  s.fleet.lockstep_timeout_ms = 1234.0;
  s.fleet.fault_seed = 99;
  s.plant.actuator_watchdog_ms = 150.0;
  s.plant.realtime.lock_all_pages = true;
  // WHEN its slice is built for each clock
  const PlantConfig realtime = plant_config(s, ClockMode::kRealtime);
  const PlantConfig lockstep = plant_config(s, ClockMode::kLockstep);
  // THEN the vessels, in order, with their initial states
  ASSERT_EQ(realtime.vessels.size(), s.vessels.size());
  for (std::size_t k = 0; k < s.vessels.size(); ++k) {
    EXPECT_EQ(realtime.vessels[k].id, s.vessels[k].id);
    EXPECT_EQ(realtime.vessels[k].initial_pose, s.vessels[k].initial_pose);
    EXPECT_EQ(realtime.vessels[k].initial_velocity, s.vessels[k].initial_velocity);
  }
  // AND the plant's rates, watchdog, thrusters and the fleet's DDS settings
  EXPECT_EQ(realtime.step_hz, s.plant.step_hz);
  EXPECT_EQ(realtime.control_rate_hz, s.firmware.control_rate_hz);
  EXPECT_EQ(realtime.duration_s, s.duration_s);
  EXPECT_EQ(realtime.actuator_watchdog_ms, 150.0);
  EXPECT_EQ(realtime.actuators.max_abs, s.plant.actuators.max_abs);
  EXPECT_EQ(realtime.state_bounds.max_speed_mps, s.plant.state_bounds.max_speed_mps);
  EXPECT_EQ(realtime.dds.domain_id, 42u);
  EXPECT_EQ(realtime.dds.transport, "udp");
  EXPECT_FALSE(realtime.dds.network_namespaces);
  EXPECT_EQ(realtime.dds.lockstep_timeout_ms, 1234.0);
  EXPECT_EQ(realtime.dds.fault_seed, 99u);
  // AND the clock: lockstep leaves Fast DDS's threads at normal scheduling; the loop is raised in both
  EXPECT_FALSE(realtime.lockstep);
  EXPECT_TRUE(lockstep.lockstep);
  EXPECT_EQ(realtime.realtime.comms.fifo_priority, s.plant.realtime.comms_fifo_priority);
  EXPECT_GT(realtime.realtime.comms.fifo_priority, 0);
  EXPECT_EQ(lockstep.realtime.comms.fifo_priority, 0);
  EXPECT_EQ(lockstep.realtime.comms.cpu, -1);
  for (const PlantConfig* c : {&realtime, &lockstep}) {
    EXPECT_EQ(c->realtime.loop.fifo_priority, s.plant.realtime.fifo_priority);
    EXPECT_EQ(c->realtime.loop.lock_memory, s.plant.realtime.lock_memory);
    EXPECT_EQ(c->realtime.loop.lock_all_pages, s.plant.realtime.lock_all_pages);
    EXPECT_EQ(c->realtime.loop.prefault_stack_bytes, static_cast<std::size_t>(s.plant.realtime.prefault_stack_kib * 1024.0));
  }
}

FaultSpec fault(FaultKind kind, double start_s) {
  FaultSpec f;
  f.kind = kind;
  f.start_s = start_s;
  return f;
}

FaultSpec network_fault(FaultKind kind, std::int32_t source, std::int32_t destination) {
  FaultSpec f = fault(kind, 1.0);
  f.links.add(source, destination);
  return f;
}

TEST_F(PlantSliceTest, TheSliceKeepsOnlyTheFaultsThePlantActsOnInFileOrder) {
  // GIVEN a timeline of every class: links between vessels, into and out of the plant, processes,
  // sensors and actuators
  Scenario s = scenario_;
  const std::int32_t v1 = fault_endpoint_of_vessel(1), v2 = fault_endpoint_of_vessel(2);
  FaultSpec bias = fault(FaultKind::kSensorBias, 2.0);
  bias.vessel = 2;
  bias.bias.x_m = 0.5;
  FaultSpec gateway = fault(FaultKind::kStopGateway, 3.0);
  gateway.end_s = 8.0;
  FaultSpec thruster = fault(FaultKind::kThrusterLost, 4.0);
  thruster.vessel = 3;
  thruster.axis = ThrusterAxis::kYaw;
  const std::vector<FaultSpec> entries{network_fault(FaultKind::kLoss, v1, v2),  bias,
                                       fault(FaultKind::kKillVessel, 5.0),        network_fault(FaultKind::kDelay, v1, kFaultEndpointPlant),
                                       gateway,                                   network_fault(FaultKind::kPartition, kFaultEndpointPlant, kFaultEndpointGateway),
                                       thruster,                                  fault(FaultKind::kFreezePlant, 6.0)};
  for (const FaultSpec& f : entries) s.faults.faults[s.faults.count++] = f;

  // WHEN the plant's slice is built
  const PlantConfig c = plant_config(s, ClockMode::kLockstep);

  // THEN it holds the sensor and actuator faults, the plant's links and the gateway's outage, in order
  ASSERT_EQ(c.faults.count, 5u);
  EXPECT_EQ(c.faults[0].kind, FaultKind::kSensorBias);
  EXPECT_EQ(c.faults[0].vessel, 2);
  EXPECT_EQ(c.faults[0].bias.x_m, 0.5);
  EXPECT_EQ(c.faults[1].kind, FaultKind::kDelay);
  EXPECT_TRUE(c.faults[1].links.contains(v1, kFaultEndpointPlant));
  EXPECT_EQ(c.faults[2].kind, FaultKind::kStopGateway);
  EXPECT_EQ(c.faults[3].kind, FaultKind::kPartition);
  EXPECT_EQ(c.faults[4].kind, FaultKind::kThrusterLost);
  EXPECT_EQ(c.faults[4].axis, ThrusterAxis::kYaw);
  // AND the truth history is sized as from the whole timeline (the gateway's outage)
  EXPECT_EQ(longest_gateway_outage_s(c.faults), longest_gateway_outage_s(s.faults));
  EXPECT_EQ(longest_gateway_outage_s(c.faults), 5.0);
  // AND it knows the run has network faults (every participant on the fault-injecting transport)
  EXPECT_TRUE(c.dds.run_has_network_faults);

  // GIVEN only a loss between two vessels THEN no entry, but still a run with network faults
  Scenario between = scenario_;
  between.faults.faults[between.faults.count++] = network_fault(FaultKind::kLoss, v1, v2);
  const PlantConfig b = plant_config(between, ClockMode::kRealtime);
  EXPECT_EQ(b.faults.count, 0u);
  EXPECT_TRUE(b.dds.run_has_network_faults);
  // GIVEN no faults THEN neither
  EXPECT_EQ(config_.faults.count, 0u);
  EXPECT_FALSE(config_.dds.run_has_network_faults);
}

}  // namespace
}  // namespace flotilla
