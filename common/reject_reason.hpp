// Why a received sample or command was refused, shared by the vessels' validation
// (firmware/comms/sample_validation.hpp) and the plant's (plant/simulation/command_screen.hpp),
// and the acceptance of a FormationCommand, which both judge alike. Pure, header-only.
#pragma once

#include <cstdint>

namespace flotilla {

// Appended only: Telemetry and the plant's log count each by its place.
enum class RejectReason : std::uint8_t {
  kAccepted,
  kNonFinite,
  kBadId,
  kBadStamp,       // negative, or inconsistent with seq x control period
  kImpossible,
  kOutOfOrder,     // older than the last accepted (a FormationCommand: a lower epoch)
  kRepeated,       // the last accepted sequence again: never refreshes freshness
  kOutsideWindow,  // ahead of or behind the receiver's clock, or beyond the mission (the plant: a
                   // command answering a sample it did not send, or none of the last it sent)
  kMissionRefused, // a FormationCommand that reuses an epoch with other content or contradicts the mission
};
constexpr int kRejectReasonCount = 9;

// What decides whether a FormationCommand may replace the mission in force.
struct MissionClaim {
  bool valid = false;       // false: no mission yet
  std::uint32_t epoch = 0;
  std::uint8_t state = 0;   // 0 waiting, 1 running, 2 stopped (msg::kMission*)
  int vessel_count = 0;
  double duration_s = 0.0;
};

enum class MissionVerdict : std::uint8_t {
  kNew,         // take it
  kSame,        // the command in force again (the gateway republishes it, a rejoining gateway resumes it): a no-op
  kOlderEpoch,  // refused, counted as out of order
  kRefused,     // refused, counted as mission refused
};

// A new command needs a strictly higher epoch; the same epoch is a no-op if the content is the
// same (same_content, compared by the caller) and refused otherwise. While a mission is waiting
// or running, a command with another vessel count or duration is refused, and so is a running
// mission sent back to waiting; stopping it (same count and duration) is legitimate.
inline MissionVerdict judge_formation_command(const MissionClaim& current, const MissionClaim& incoming, bool same_content) noexcept {
  if (!current.valid) return MissionVerdict::kNew;
  if (incoming.epoch < current.epoch) return MissionVerdict::kOlderEpoch;
  if (incoming.epoch == current.epoch) return same_content ? MissionVerdict::kSame : MissionVerdict::kRefused;
  constexpr std::uint8_t kWaiting = 0, kRunning = 1, kStopped = 2;
  if (current.state != kStopped) {
    if (incoming.vessel_count != current.vessel_count || incoming.duration_s != current.duration_s)
      return MissionVerdict::kRefused;
    if (current.state == kRunning && incoming.state == kWaiting) return MissionVerdict::kRefused;
  }
  return MissionVerdict::kNew;
}

// "accepted", "non_finite", ... (the Telemetry fields' suffixes).
inline const char* reject_reason_name(RejectReason reason) noexcept {
  switch (reason) {
    case RejectReason::kAccepted: return "accepted";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kBadId: return "bad_id";
    case RejectReason::kBadStamp: return "bad_stamp";
    case RejectReason::kImpossible: return "impossible";
    case RejectReason::kOutOfOrder: return "out_of_order";
    case RejectReason::kRepeated: return "repeated";
    case RejectReason::kOutsideWindow: return "outside_window";
    case RejectReason::kMissionRefused: return "mission_refused";
  }
  return "?";
}

}  // namespace flotilla
