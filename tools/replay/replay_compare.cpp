#include "tools/replay/replay_compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace flotilla {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

double relative_difference(double a, double b) {
  if (same_bits(a, b)) return 0.0;
  if (std::isnan(a) || std::isnan(b)) return 1.0;
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale == 0.0 ? 0.0 : std::abs(a - b) / scale;
}

}  // namespace

bool ReplayTally::compare(std::size_t segment, std::uint64_t tick_index, const record::TickOutputs& recorded,
                          const record::TickOutputs& replayed) {
  ++ticks;
  bool equal = true;
  auto note = [&](const std::string& field, double a, double b, double& max_rel, double rel) {
    max_rel = std::max(max_rel, rel);
    if (same_bits(a, b)) return;
    if (equal && !first_difference) first_difference = ReplayDifference{segment, tick_index, field, a, b};
    equal = false;
  };
  note("publish_command", recorded.publish_command, replayed.publish_command, max_rel_publish_command,
       recorded.publish_command == replayed.publish_command ? 0.0 : 1.0);
  note("mode", static_cast<double>(recorded.mode), static_cast<double>(replayed.mode), max_rel_mode,
       recorded.mode == replayed.mode ? 0.0 : 1.0);
  note("mode_reasons", recorded.mode_reasons, replayed.mode_reasons, max_rel_mode_reasons,
       recorded.mode_reasons == replayed.mode_reasons ? 0.0 : 1.0);
  for (int k = 0; k < 3; ++k) {
    note("tau_n[" + std::to_string(k) + "]", recorded.tau_n(k), replayed.tau_n(k), max_rel_tau,
         relative_difference(recorded.tau_n(k), replayed.tau_n(k)));
  }
  for (int k = 0; k < kParameterCount; ++k) {
    note("theta_hat[" + std::to_string(k) + "]", recorded.theta_hat(k), replayed.theta_hat(k), max_rel_theta_hat,
         relative_difference(recorded.theta_hat(k), replayed.theta_hat(k)));
  }
  if (equal) ++ticks_matched;
  return equal;
}

}  // namespace flotilla
