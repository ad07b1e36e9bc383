#include "plant/simulation/actuator_latency.hpp"

namespace flotilla {

void ActuatorLatency::retire(Slot& slot) noexcept {
  if (slot.used && !slot.answered) ++unanswered_;
  slot = Slot{};
}

void ActuatorLatency::on_sample_sent(std::uint64_t seq, std::int64_t sent_ns) noexcept {
  Slot& slot = slots_[seq % kSlots];
  if (slot.used && slot.seq == seq) return;  // sent again (a resend of the same tick): keep the first
  retire(slot);
  slot = Slot{seq, sent_ns, true, false};
  ++sent_;
}

void ActuatorLatency::on_command(std::uint64_t sensor_seq, std::int64_t received_ns) noexcept {
  Slot& slot = slots_[sensor_seq % kSlots];
  if (!slot.used || slot.seq != sensor_seq || slot.answered) return;  // unknown, too old, or a repeat
  slot.answered = true;
  ++answered_;
  histogram_.record_ns(received_ns - slot.sent_ns);
  const Slot& next = slots_[(sensor_seq + 1) % kSlots];
  if (next.used && next.seq == sensor_seq + 1 && next.sent_ns <= received_ns) ++late_;
}

void ActuatorLatency::finish() noexcept {
  for (Slot& slot : slots_) retire(slot);
}

}  // namespace flotilla
