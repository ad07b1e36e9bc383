// The water of the whole fleet: every vessel's dynamics integrated with a fixed RK4 step,
// each vessel's last command held (zero-order hold) through its actuators (per-axis limits, an
// optional rate limit, saturation counted), an actuator watchdog that zeroes a silent vessel's
// thrust, and seeded sensor noise. A vessel whose state would become non-finite or leave the
// physical bounds (plant.state_bounds) is lost: recorded with time and cause, and held where it
// was, at rest; its state never becomes non-finite. No DDS, no config parsing: built from the
// plant's slice (plant_config.hpp), driven by the plant process.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "model/actuators.hpp"
#include "model/vessel_dynamics.hpp"
#include "plant/simulation/plant_checkpoint.hpp"
#include "plant/simulation/plant_config.hpp"

namespace flotilla {

struct PlantVessel {
  std::int32_t id = 0;
  VesselState state;
  Vector3 commanded_tau_n = Vector3::Zero();  // the last command received, as asked
  Vector3 applied_tau_n = Vector3::Zero();    // what the thrusters give (saturated, rate limited; zero when the watchdog tripped)
  ActuatorState actuators;
  double last_command_s = 0.0;                // on the watchdog's clock
  bool watchdog_tripped = false;
  std::uint64_t commands_received = 0;
  std::uint64_t commands_saturated = 0;       // commands that asked for more than an axis's limit
  SaturatedAxes saturated_axes = 0;           // of the last command
  VesselLoss lost = VesselLoss::kNone;        // kNone: in the water
  double lost_s = 0.0;                        // mission time of the loss
};

class FleetPlant {
 public:
  explicit FleetPlant(const PlantConfig& config);

  // Mission time now: step_index / step_hz (the same arithmetic as the offline reproduction).
  double time_s() const { return static_cast<double>(step_index_) / step_hz_; }
  long long step_index() const { return step_index_; }
  long long substeps_per_tick() const { return substeps_; }
  long long tick() const { return step_index_ / substeps_; }
  long long final_tick() const { return final_tick_; }

  std::size_t vessel_count() const { return vessels_.size(); }
  const PlantVessel& vessel(std::size_t index) const { return vessels_[index]; }
  // Index of vessel id, or -1.
  int index_of(std::int32_t vessel_id) const;

  // A command from vessel `index`, received at `now_s` on the watchdog's clock.
  void apply_command(std::size_t index, const Vector3& tau_n, double now_s);
  // Vessels lost so far.
  int lost_count() const;

  // Zeroes the applied thrust of every vessel whose last command is older than timeout_s.
  void update_watchdog(double now_s, double timeout_s);
  // Starts every vessel's watchdog clock (no command yet) at now_s.
  void reset_watchdog_clock(double now_s);

  // One fine RK4 step of every vessel with its applied thrust held.
  void step();
  // The substeps of one control tick.
  void advance_tick();

  // What vessel `index`'s sensors measure now (truth plus the scenario's seeded noise).
  VesselState measure(std::size_t index);

  // The water now, and back to such a state (a restarted plant process): the mission step and
  // every vessel's pose and velocity; commands and thrust start again from zero.
  PlantCheckpoint checkpoint() const;
  void restore(const PlantCheckpoint& checkpoint);

 private:
  VesselDynamics dynamics_;
  StateBounds bounds_;
  std::vector<PlantVessel> vessels_;
  double step_hz_;
  long long substeps_;
  long long final_tick_;
  long long step_index_ = 0;
  PlantSensorNoise noise_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace flotilla
