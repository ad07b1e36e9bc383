#include "plant/simulation/command_screen.hpp"

namespace flotilla {

void SentSamples::on_sent(std::uint64_t seq) noexcept {
  seq_[seq % kWindow] = seq;
  used_[seq % kWindow] = true;
}

bool SentSamples::sent(std::uint64_t seq) const noexcept { return used_[seq % kWindow] && seq_[seq % kWindow] == seq; }

RejectReason screen_command(const SentSamples& sent, long long sensor_seq, bool lockstep, long long tick,
                            long long last_taken) noexcept {
  if (sensor_seq < 0 || !sent.sent(static_cast<std::uint64_t>(sensor_seq))) return RejectReason::kOutsideWindow;
  if (lockstep && sensor_seq != tick) return RejectReason::kOutOfOrder;
  if (lockstep && sensor_seq == last_taken) return RejectReason::kRepeated;  // the tick is answered once
  if (!lockstep && sensor_seq < last_taken) return RejectReason::kOutOfOrder;
  return RejectReason::kAccepted;
}

std::uint64_t RejectTally::rejected() const noexcept {
  std::uint64_t sum = 0;
  for (std::size_t k = 1; k < counts_.size(); ++k) sum += counts_[k];
  return sum;
}

}  // namespace flotilla
