// Whether the fleet is up, before the mission starts: every link the mission needs carries data,
// not only discovered (with DDS Security each endpoint pair is keyed on its own, and a token lost
// at start-up is sent again only seconds later). Every vessel 1..N has sent Telemetry whose newest
// sample says it
//   - hears the neighbours it must (neighbour_count: N - 1, every other vessel, or with a limited
//     neighbourhood the vessels near its start): the vessels' NavState links;
//   - holds the waiting mission (mission_epoch >= 1): the gateway's FormationCommand link to it;
//   - has accepted a SensorState (sensor_heard): the plant's link to it;
// and the plant has sent PlantTruth of every vessel saying it has taken that vessel's (waiting)
// commands (commands_heard): the vessel's link to the plant. Pure (no Fast DDS).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gateway/recording/telemetry_log.hpp"
#include "gateway/recording/truth_assembler.hpp"

namespace flotilla::gateway {

class StartupTracker {
 public:
  // expected[i]: how many neighbours vessel i + 1 must hear; empty: every vessel all the others.
  explicit StartupTracker(int vessel_count, std::vector<int> expected = {});

  void note_telemetry(const TelemetryRecord& telemetry);
  void note_truth(const VesselTruth& truth);

  int vessels_up() const;
  int vessels_heard() const;  // vessels that sent at least one Telemetry
  bool plant_up() const;      // truth of every vessel seen, and the commands of every vessel heard
  bool fleet_up() const { return vessels_up() == vessel_count_ && plant_up(); }

  // "vessels up 3/4, plant up" (or "plant: truth of 2/4 vessels", "plant: hears 3/4 vessels").
  std::string progress() const;
  // What is missing, one line: "vessel 2: no telemetry; vessel 3: sees 1/3 neighbours, no
  // SensorState yet; plant: no truth of vessel(s) 2, 4; plant: no commands from vessel(s) 3".
  std::string missing() const;

 private:
  struct VesselReport {
    int neighbours = -1;  // newest neighbour_count, -1: no telemetry yet
    bool holds_mission = false;
    bool sensor_heard = false;
  };
  bool up(std::size_t index) const;
  std::string vessel_missing(std::size_t index) const;

  int vessel_count_;
  std::vector<int> expected_;  // neighbours each vessel must hear
  std::vector<VesselReport> vessels_;
  std::vector<bool> truth_;
  std::vector<bool> commands_heard_;
};

}  // namespace flotilla::gateway
