// The gateway's record of a mission: ground truth in, trajectory rows and separations out.
// Complete ticks of the TruthAssembler become RunRecorder rows at every sample time (eta_d from
// the mission's reference and formation schedule, tau = the thrust the plant applied), and every
// complete tick is a separation sample. Pure (no Fast DDS): the same RunRecorder, hence the same
// trajectory.csv and metrics, as the offline reproduction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/results/run_recorder.hpp"
#include "gateway/app/gateway_config.hpp"
#include "gateway/recording/truth_assembler.hpp"

namespace flotilla::gateway {

// The fleet at the newest complete tick (for the status line).
struct FleetSnapshot {
  bool valid = false;
  std::uint64_t seq = 0;
  double t_s = 0.0;
  double min_distance_m = 0.0;   // smallest pairwise distance now (NaN if a position is NaN)
  double max_pos_error_m = 0.0;  // largest |p_i - p_di| now (NaN if one is NaN)
  int watchdog_tripped = 0;      // vessels whose thrust the plant zeroed
  int lost = 0;                  // vessels the plant lost (PlantTruth.lost_cause)
};

// A vessel the plant lost: its state would have become non-finite or left plant.state_bounds.
struct LostVessel {
  std::int32_t vessel_id = 0;
  double t_s = 0.0;
  std::uint8_t cause = 0;  // PlantTruth.lost_cause
};
const char* lost_cause_name(std::uint8_t cause);  // vessel_loss_name of the PlantTruth code

class MissionRecorder {
 public:
  explicit MissionRecorder(const GatewayConfig& config);

  TruthOutcome add_truth(const VesselTruth& sample) { return assembler_.add(sample); }

  // Moves every complete tick into the record; returns how many were moved.
  std::size_t process();

  // The final tick has been recorded.
  bool complete() const { return final_recorded_; }

  const RunRecorder& run() const { return run_; }
  const TruthAssembler& assembler() const { return assembler_; }
  const SampleSchedule& schedule() const { return schedule_; }
  const FleetSnapshot& latest() const { return latest_; }
  // Every vessel's row at the newest complete tick (its truth with eta_d), vessel 1 first.
  const std::vector<TrajectoryRow>& latest_rows() const { return latest_rows_; }
  std::uint64_t ticks_recorded() const { return ticks_recorded_; }
  std::uint64_t sample_times_recorded() const { return sample_times_; }
  // In the order the plant lost them.
  const std::vector<LostVessel>& lost_vessels() const { return lost_; }
  // Per vessel (index i: vessel i + 1), at the newest complete tick.
  const std::vector<double>& commands_saturated() const { return commands_saturated_; }

 private:
  ReferenceSpec reference_;
  FormationSchedule formation_;
  SampleSchedule schedule_;
  TruthAssembler assembler_;
  RunRecorder run_;
  FleetSnapshot latest_;
  std::vector<TrajectoryRow> latest_rows_;
  std::vector<Vector2> positions_m_;
  std::vector<LostVessel> lost_;
  std::vector<double> commands_saturated_;
  std::uint64_t ticks_recorded_ = 0;
  std::uint64_t sample_times_ = 0;
  bool final_recorded_ = false;
};

}  // namespace flotilla::gateway
