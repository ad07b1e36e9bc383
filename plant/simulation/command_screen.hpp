// What the plant checks of a vessel's ActuatorCommand before it may reach the water, beyond the
// comms' id and finiteness: the sensor_seq it answers must be one of the samples the plant sent
// to that vessel, among the last kWindow ticks' (a command for a sample never sent, e.g. a forged
// huge sensor_seq, would otherwise become the vessel's newest and shut out its genuine ones);
// and, as before, not older than the last taken (real time) or the tick's (lockstep). The thrust
// itself is saturated to plant.actuators by the vessel's actuators (FleetPlant). Rejections are
// counted per vessel and cause (RejectTally). Pure, fixed size.
#pragma once

#include <array>
#include <cstdint>

#include "common/reject_reason.hpp"

namespace flotilla {

// The SensorState sequences sent to one vessel: slot seq % kWindow holds the newest sent. A
// sequence is "sent" while no later one of the same slot was: during a sensor dropout nothing is
// sent, so the last sample before it stays answerable however long the dropout lasts.
class SentSamples {
 public:
  static constexpr std::size_t kWindow = 1024;  // 10.24 s at 100 Hz
  void on_sent(std::uint64_t seq) noexcept;
  bool sent(std::uint64_t seq) const noexcept;

 private:
  std::array<std::uint64_t, kWindow> seq_{};
  std::array<bool, kWindow> used_{};
};

// A command's answered sequence judged: sensor_seq < 0 is one that does not fit a long long.
// last_taken: the sensor_seq of the vessel's last command taken (-1: none yet).
//   lockstep:  it must answer `tick` (an older tick's: out of order), and only once (a second
//              command for the tick is a repeat: it would count as another vessel's answer);
//   real time: not older than last_taken (the same again passes: a vessel in failsafe keeps
//              answering its last sample, and those commands feed the watchdog).
RejectReason screen_command(const SentSamples& sent, long long sensor_seq, bool lockstep, long long tick,
                            long long last_taken) noexcept;

// Refused commands of one vessel, by cause.
class RejectTally {
 public:
  // True the first time this cause is counted (log it then).
  bool count(RejectReason reason) noexcept { return ++counts_[static_cast<std::size_t>(reason)] == 1; }
  std::uint64_t of(RejectReason reason) const noexcept { return counts_[static_cast<std::size_t>(reason)]; }
  std::uint64_t rejected() const noexcept;  // every cause but kAccepted

 private:
  std::array<std::uint64_t, kRejectReasonCount> counts_{};
};

}  // namespace flotilla
