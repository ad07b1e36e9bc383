// Between the vessel's DDS messages (idl/flotilla.idl) and the executive's values: a
// FormationCommand as the mission, a state sample's fields for validation, a step's report as
// Telemetry. No DDS entities here, only the generated types.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

#include "firmware/comms/sample_validation.hpp"
#include "firmware/executive/mailboxes.hpp"
#include "flotilla.h"

namespace flotilla {

struct RejectCounters {
  std::atomic<std::uint64_t> non_finite{0}, bad_id{0}, bad_stamp{0}, impossible{0}, out_of_order{0}, accepted{0};
  std::atomic<std::uint64_t> repeated{0}, outside_window{0}, mission_refused{0};
  void count(RejectReason reason) noexcept;
};

template <typename Msg>
StateFields state_fields(const Msg& m) {
  StateFields f;
  f.vessel_id = m.vessel_id();
  f.seq = m.seq();
  f.stamp_s = m.stamp_s();
  f.eta = m.eta();
  f.nu = m.nu();
  if constexpr (std::is_same_v<Msg, msg::SensorState>) {
    f.running = m.mission_running();
  } else {
    f.running = m.mode() != msg::kModeWaiting;
  }
  return f;
}

// The parts of a FormationCommand that decide whether it may replace the mission in force.
inline MissionClaim mission_claim(const MissionSnapshot& m) {
  return MissionClaim{m.valid, m.epoch, m.state, m.vessel_count, m.duration_s};
}

inline Pose to_pose(const std::array<double, 3>& a) { return Pose(a[0], a[1], a[2]); }

// A FormationCommand as the mission the control law uses; false if it is malformed.
bool to_mission(const msg::FormationCommand& command, std::int32_t own_id, MissionSnapshot& out);

// The last mode transitions, for Telemetry (at most 8 between two Telemetry samples).
struct RecentTransitions {
  std::array<ModeTransitionEvent, 8> events{};
  int count = 0;
  std::uint64_t total = 0;
  void add(const ModeTransitionEvent& event);
};

// A waiting vessel's command: zero thrust, answering no sample, mode waiting (never applied: the
// plant takes it as evidence of the link).
void fill_waiting_command(msg::ActuatorCommand& command);
// The step's report, loop statistics, rejection counters and recent transitions as Telemetry.
void fill_telemetry(msg::Telemetry& telemetry, const StepReport& report, const LoopStats& stats,
                    const RejectCounters& rejects, const RecentTransitions& recent);

}  // namespace flotilla
