// Whether the fleet is up, before the mission starts: every vessel 1..N has sent Telemetry whose
// neighbour_count (its newest sample) is the count it must hear: N - 1, every other vessel, or
// with a limited neighbourhood the vessels near its start; and the plant has sent PlantTruth of
// every vessel. Pure (no Fast DDS).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace flotilla::gateway {

class StartupTracker {
 public:
  // expected[i]: how many neighbours vessel i + 1 must hear; empty: every vessel all the others.
  explicit StartupTracker(int vessel_count, std::vector<int> expected = {});

  void note_telemetry(std::int32_t vessel_id, std::uint16_t neighbour_count);
  void note_truth(std::int32_t vessel_id);

  int vessels_up() const;
  int vessels_heard() const;  // vessels that sent at least one Telemetry
  bool plant_up() const;  // truth of every vessel seen
  bool fleet_up() const { return vessels_up() == vessel_count_ && plant_up(); }

  // "vessels up 3/4, plant up" (or "plant: truth of 2/4 vessels").
  std::string progress() const;
  // What is missing, one line: "vessel 2: no telemetry; vessel 3: sees 1/3 neighbours; plant: no truth of vessels 2,
  // 4".
  std::string missing() const;

 private:
  int vessel_count_;
  std::vector<int> expected_;    // neighbours each vessel must hear
  std::vector<int> neighbours_;  // newest neighbour_count per vessel, -1: no telemetry yet
  std::vector<bool> truth_;
};

}  // namespace flotilla::gateway
