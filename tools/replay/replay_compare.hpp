// Bit-exact comparison of a vessel's recorded outputs with a replay's, tick by tick (tools/replay).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "firmware/executive/tick_record.hpp"

namespace flotilla {

struct ReplayDifference {
  std::size_t segment = 0;       // which record file (a restarted vessel has several)
  std::uint64_t tick_index = 0;  // the executive's step count in that segment
  std::string field;             // e.g. "tau_n[1]", "theta_hat[7]", "mode"
  double recorded = 0.0;
  double replayed = 0.0;
};

// Over every tick compared: the largest relative difference per output,
// |a - b| / max(|a|, |b|) (0 when both are 0; 1 for a mode, reason or flag that differs).
struct ReplayTally {
  std::uint64_t ticks = 0;
  std::uint64_t ticks_matched = 0;
  std::optional<ReplayDifference> first_difference;
  double max_rel_tau = 0.0;
  double max_rel_theta_hat = 0.0;
  double max_rel_mode = 0.0;
  double max_rel_mode_reasons = 0.0;
  double max_rel_publish_command = 0.0;

  // Compares one tick; true if every output is bit-equal.
  bool compare(std::size_t segment, std::uint64_t tick_index, const record::TickOutputs& recorded,
               const record::TickOutputs& replayed);
};

}  // namespace flotilla
