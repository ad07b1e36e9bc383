// The readers of a scenario file's sections (private to flotilla_config), one translation unit
// per group of sections; scenario_loader.cpp calls them in file order. Each refuses a bad value
// by throwing a scenario_yaml::Failure (yaml_reader.hpp) naming the dotted key and what is allowed.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/config/yaml_reader.hpp"
#include "firmware/control/neighbour_table.hpp"  // kMaxNeighbours

namespace flotilla::scenario_yaml {

// Shared by more than one section.
constexpr std::size_t kVesselCapacity = static_cast<std::size_t>(kMaxNeighbours) + 1;
constexpr Range kOffset = symmetric(1e4);  // formation offsets (and sensor biases), m
// The keys of an entry of vessels: (read_vessels; mmsi and name by read_shore).
inline const std::vector<std::string> kVesselEntryKeys = {"offset_m", "initial_position_m", "initial_heading_rad",
                                                     "initial_velocity_body", "mmsi", "name"};

// load_model.cpp: vessel_model, disturbance.
VesselParameters read_vessel_model(const Field& field);
DisturbanceSpec read_disturbance(const Field& field);

// load_mission.cpp: reference, vessels, the formation and formation_changes.
ReferenceSpec read_reference(const Field& field);
std::vector<VesselSpec> read_vessels(const Field& field);
// The initial formation (the vessels' offsets) and the top level's optional formation_changes.
FormationSchedule read_formation(const Section& top, const std::vector<VesselSpec>& vessels, double duration_s);

// load_controller.cpp: controller, firmware (adaptation, reentry, realtime, timing_budget).
enum class ThetaHatStart { kZero, kModel };

struct ControllerSection {
  ControllerConfig config;
  ThetaHatStart theta_hat_start = ThetaHatStart::kZero;
};

ControllerSection read_controller(const Field& field, const std::vector<VesselSpec>& vessels, double duration_s);
FirmwareSpec read_firmware(const Field& field, const ControllerConfig& controller);
// firmware.realtime (`vessel`: with warmup_cycles) or plant.realtime.
RealtimeSpec read_realtime(const Field& field, bool vessel);

// load_plant.cpp: plant (actuators, state_bounds, sensor_noise, realtime).
PlantSpec read_plant(const Field& field, double control_rate_hz);

// load_fleet.cpp: fleet.
FleetSpec read_fleet(const Field& field, double control_rate_hz, std::size_t vessel_count);

// load_shore.cpp: shore (geodetic origin, NMEA output) and each vessel's AIS identity (the
// entries of vessels:, `mmsi` and `name`; defaults where absent).
ShoreSpec read_shore(const Field& shore, const Field& vessels);

// load_faults.cpp: faults.
FaultTimeline read_faults(const Field& field, double duration_s, std::size_t vessel_count);
// Refuses the network kinds that fleet.network namespaces cannot apply.
void require_namespace_faults(const Field& field, const FaultTimeline& timeline);

// load_checks.cpp: checks (continuous, sampled, fleet) into the scenario's check lists.
void read_checks(const Field& field, std::size_t vessel_count, Scenario& scenario);

}  // namespace flotilla::scenario_yaml
