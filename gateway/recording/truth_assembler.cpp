#include "gateway/recording/truth_assembler.hpp"

#include <algorithm>
#include <cmath>

namespace flotilla::gateway {

TruthAssembler::TruthAssembler(int vessel_count, std::uint64_t final_seq, std::size_t max_pending_ticks)
    : vessel_count_(std::max(vessel_count, 1)),
      final_seq_(final_seq),
      max_pending_ticks_(std::max<std::size_t>(max_pending_ticks, 1)),
      newest_seq_(static_cast<std::size_t>(vessel_count_)) {}

TruthOutcome TruthAssembler::add(const VesselTruth& sample) {
  if (sample.vessel_id < 1 || sample.vessel_id > vessel_count_) return TruthOutcome::kBadVessel;
  if (sample.seq > final_seq_) return TruthOutcome::kBeyondFinal;
  const auto index = static_cast<std::size_t>(sample.vessel_id - 1);
  std::optional<std::uint64_t>& newest = newest_seq_[index];
  newest = newest ? std::max(*newest, sample.seq) : sample.seq;
  if (sample.seq < next_unsettled_) {
    release();  // this vessel moving on may complete an older tick
    return TruthOutcome::kTooOld;
  }

  auto found = pending_.find(sample.seq);
  if (found == pending_.end()) {
    if (pending_.size() >= max_pending_ticks_) {
      // Memory bound: give up the oldest incomplete tick (and any unseen ones before it).
      give_up_before(pending_.begin()->first + 1);
      if (sample.seq < next_unsettled_) return TruthOutcome::kTooOld;
    }
    Pending fresh;
    fresh.vessels.resize(static_cast<std::size_t>(vessel_count_));
    found = pending_.emplace(sample.seq, std::move(fresh)).first;
  }
  Pending& tick = found->second;
  std::optional<VesselTruth>& slot = tick.vessels[index];
  const bool replaced = slot.has_value();
  slot = sample;
  if (!replaced) ++tick.received;
  release();
  return replaced ? TruthOutcome::kReplaced : TruthOutcome::kAccepted;
}

void TruthAssembler::release() {
  // A tick can complete once every vessel has delivered a later seq (no repeat of it can
  // follow), or when it is the final tick.
  std::uint64_t horizon = final_seq_;
  for (const auto& newest : newest_seq_) {
    if (!newest) return;  // a vessel never heard of: no tick can be complete
    horizon = std::min(horizon, *newest);
  }
  auto it = pending_.begin();
  while (it != pending_.end() && (it->first < horizon || it->first == final_seq_)) {
    if (it->second.received < vessel_count_) {
      ++it;  // can no longer fill (each vessel's samples arrive in order); given up below
      continue;
    }
    const std::uint64_t seq = it->first;
    CompleteTick complete;
    complete.seq = seq;
    complete.vessels.reserve(it->second.vessels.size());
    for (const auto& v : it->second.vessels) complete.vessels.push_back(*v);
    pending_.erase(it);
    give_up_before(seq);
    ready_.push_back(std::move(complete));
    last_complete_ = seq;
    next_unsettled_ = seq + 1;
    it = pending_.begin();
  }
}

void TruthAssembler::give_up_before(std::uint64_t seq) {
  // Ticks in [next_unsettled_, seq) that never completed: those held lack some samples, those
  // never seen lack all of them.
  if (seq <= next_unsettled_) return;
  std::uint64_t held_missing = 0;
  std::uint64_t held_ticks = 0;
  for (auto it = pending_.begin(); it != pending_.end() && it->first < seq;) {
    held_missing += static_cast<std::uint64_t>(vessel_count_ - it->second.received);
    ++held_ticks;
    it = pending_.erase(it);
  }
  const std::uint64_t span = seq - next_unsettled_;
  ticks_incomplete_ += span;
  samples_missing_ += held_missing + (span - held_ticks) * static_cast<std::uint64_t>(vessel_count_);
  next_unsettled_ = seq;
}

bool TruthAssembler::pop_complete(CompleteTick& out) {
  if (ready_.empty()) return false;
  out = std::move(ready_.front());
  ready_.pop_front();
  return true;
}

SampleSchedule SampleSchedule::make(double duration_s, double sample_period_s, double control_rate_hz) {
  SampleSchedule schedule;
  schedule.control_rate_hz = control_rate_hz;
  const long long stride = std::llround(sample_period_s * control_rate_hz);
  schedule.stride = static_cast<std::uint64_t>(std::max(stride, 1LL));
  schedule.final_seq = static_cast<std::uint64_t>(std::max(std::llround(duration_s * control_rate_hz), 0LL));
  return schedule;
}

}  // namespace flotilla::gateway
