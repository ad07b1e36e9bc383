// The vessel computer's control step, as the control thread runs it: take the latest own state,
// neighbour table and mission; decide the mode; step the sampled-data formation controller;
// produce the command. No DDS, no logging, no heap, noexcept.
#pragma once

#include <array>
#include <climits>

#include "firmware/executive/mailboxes.hpp"
#include "firmware/executive/neighbourhood.hpp"

namespace flotilla {

struct ExecutiveConfig {
  std::int32_t vessel_id = 1;
  ControllerConfig controller;
  ParameterVector theta_hat_initial = ParameterVector::Zero();
  double control_period_s = 0.01;
  std::int64_t sensor_timeout_ns = 50'000'000;
  std::int64_t nav_timeout_ns = 100'000'000;
  // A neighbour silent for longer than nav_timeout is still physically there: it stays in the
  // table as an obstacle only (NeighbourEntry::obstacle_only), its position dead-reckoned from its
  // last state for up to neighbour_predict_ns more, then held where the prediction ended (velocity
  // zero), until it has been silent for neighbour_forget_ns; then it is dropped.
  std::int64_t neighbour_predict_ns = 1'000'000'000;
  std::int64_t neighbour_forget_ns = 30'000'000'000;
  // Limited (the local potential): the table holds only the vessels within its table radius, and
  // a vessel is degraded (neighbour lost) only when one of those is silent. Not limited: every
  // vessel of the mission, and degraded when any one is not heard.
  Neighbourhood neighbourhood;
  // Own sensor stale (failsafe): false, zero thrust at once; true, the last command before the
  // failsafe is held for hold_last_command_ns of staleness, then zero thrust.
  bool hold_last_command = false;
  std::int64_t hold_last_command_ns = 0;
  // Hysteresis: a mode entered on a timeout is left only once the link has been healthy (fresh
  // within its timeout on every step) this long. Own sensor: failsafe, zero thrust, until then.
  // A neighbour lost and heard again stays an obstacle only (and the vessel degraded) until then.
  std::int64_t sensor_recovery_ns = 0;
  std::int64_t nav_recovery_ns = 0;
  // A restarted vessel's checkpoint (Theta_hat and its mission time): used only if, at the first
  // step of the mission, it is at most checkpoint_max_age_s old; else theta_hat_initial.
  bool checkpoint_valid = false;
  double checkpoint_stamp_s = 0.0;
  ParameterVector checkpoint_theta_hat = ParameterVector::Zero();
  double checkpoint_max_age_s = 30.0;
};

// What became of a restarted vessel's checkpoint at its first running step.
enum class CheckpointUse : std::uint8_t { kNone, kPending, kUsed, kTooOld };

class VesselExecutive {
 public:
  explicit VesselExecutive(const ExecutiveConfig& config) noexcept;

  StepReport step(const SensorSample& sensor, const NeighbourSnapshot& neighbours, const MissionSnapshot& mission,
                  std::int64_t now_ns) noexcept;

  VesselMode mode() const noexcept { return mode_; }
  TransitionRing& transitions() noexcept { return transitions_; }
  const SampledFormationController& controller() const noexcept { return controller_; }
  const NeighbourTable& neighbour_table() const noexcept { return table_; }  // as the last step used it
  CheckpointUse checkpoint_use() const noexcept { return checkpoint_use_; }
  double checkpoint_age_s() const noexcept { return checkpoint_age_s_; }
  std::uint64_t saturated_steps() const noexcept { return saturated_steps_; }

 private:
  // clock_s: the vessel's own clock at the step (mission time), the transition's stamp.
  void enter(VesselMode mode, std::uint32_t reasons, double clock_s) noexcept;
  // own: this vessel's pose (null before its first sample: the neighbourhood is not limited then).
  void fill_neighbour_table(const NeighbourSnapshot& neighbours, const MissionSnapshot& mission, const Pose* own,
                            double t_s, std::int64_t now_ns, bool running, StepReport& report) noexcept;
  void decide_checkpoint(double t_s) noexcept;
  bool neighbour_lost(const StepReport& report, const MissionSnapshot& mission) const noexcept;
  StepReport& finish(StepReport& report) const noexcept;  // the mode, reasons and estimate into it
  Vector3 fly(const SensorSample& sensor, const MissionSnapshot& mission, double t_s, StepReport& report) noexcept;
  Vector3 command_in_mode(VesselMode mode, const Vector3& tau, std::uint32_t reasons, std::int64_t stale_ns) noexcept;
  // True when the own sensor link has been healthy for sensor_recovery_ns (or was never lost).
  bool sensor_recovered(bool stale, std::int64_t now_ns) noexcept;

  ExecutiveConfig config_;
  SampledFormationController controller_;
  VesselMode mode_ = VesselMode::kWaiting;
  std::uint32_t reasons_ = reason_bit(ModeReason::kNoMission);
  bool stepped_ = false;
  std::uint64_t last_stepped_seq_ = 0;
  Vector3 last_tau_n_ = Vector3::Zero();
  Vector3 last_nominal_tau_n_ = Vector3::Zero();  // the last command outside failsafe
  ControllerDiagnostics last_diagnostics_;
  std::uint64_t steps_ = 0;
  std::uint64_t saturated_steps_ = 0;
  bool flying_ = false;  // the last step flew the law (nominal or degraded)
  bool hold_expired_ = false;  // failsafe with hold_last_command: the hold ran out
  // Hysteresis: since when a lost link has been healthy again; kNeverLost, or kLost while unhealthy.
  static constexpr std::int64_t kNeverLost = INT64_MIN;
  static constexpr std::int64_t kLost = INT64_MAX;
  std::int64_t sensor_healthy_since_ns_ = kNeverLost;
  std::array<std::int64_t, kMaxVessels + 1> neighbour_healthy_since_ns_{};  // by vessel id
  // Limited neighbourhood: the stamp of a silent neighbour's last state once it was beyond the
  // table radius (forgotten until a newer state comes); NaN: none. By vessel id.
  std::array<double, kMaxVessels + 1> forgotten_stamp_s_{};
  CheckpointUse checkpoint_use_ = CheckpointUse::kNone;
  double checkpoint_age_s_ = 0.0;
  NeighbourTable table_;
  TransitionRing transitions_;
};

}  // namespace flotilla
