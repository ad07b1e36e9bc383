#include "gateway/recording/truth_gap_filler.hpp"

#include <algorithm>
#include <utility>

namespace flotilla::gateway {

TruthGapFiller::TruthGapFiller(int vessel_count, std::uint64_t first_missing_seq)
    : vessel_count_(std::max(vessel_count, 1)), first_(first_missing_seq), lowest_missing_(first_missing_seq) {}

TruthGapFiller::Live TruthGapFiller::on_live(const VesselTruth& sample, double now_s) {
  if (!open_) return Live::kRecord;
  if (!gap_end_) {
    if (sample.seq <= first_) {  // nothing was missed
      close(false);
      return Live::kRecord;
    }
    gap_end_ = sample.seq - 1;
    gap_known_s_ = now_s;
    missing_ = (*gap_end_ - first_ + 1) * static_cast<std::uint64_t>(vessel_count_);
    have_.assign(static_cast<std::size_t>(missing_), false);
  }
  if (sample.seq < first_) return Live::kRecord;  // the assembler has settled it already
  if (sample.seq <= *gap_end_) {
    note(sample, now_s);
    return Live::kRecord;
  }
  held_.push_back(sample);
  if (held_.size() > kMaxHeldSamples) close(true);
  return Live::kHeld;
}

bool TruthGapFiller::on_replayed(const VesselTruth& sample, double now_s) {
  if (!open_ || !gap_end_ || sample.seq < first_ || sample.seq > *gap_end_) return false;
  return note(sample, now_s);
}

bool TruthGapFiller::note(const VesselTruth& sample, double now_s) {
  if (sample.vessel_id < 1 || sample.vessel_id > vessel_count_) return false;
  const auto n = static_cast<std::uint64_t>(vessel_count_);
  const std::size_t index = static_cast<std::size_t>((sample.seq - first_) * n + static_cast<std::uint64_t>(sample.vessel_id - 1));
  if (have_[index]) return false;
  have_[index] = true;
  ++filled_;
  --missing_;
  last_progress_s_ = now_s;
  quiet_requests_ = 0;
  while (lowest_missing_ <= *gap_end_) {
    const std::size_t base = static_cast<std::size_t>((lowest_missing_ - first_) * n);
    if (!std::all_of(have_.begin() + static_cast<std::ptrdiff_t>(base),
                     have_.begin() + static_cast<std::ptrdiff_t>(base + n), [](bool b) { return b; }))
      break;
    ++lowest_missing_;
  }
  if (missing_ == 0) close(false);
  return true;
}

std::optional<TruthGapFiller::Request> TruthGapFiller::request_due(double now_s, bool can_send) {
  if (!open_ || !gap_end_) return std::nullopt;
  if (!can_send) {
    if (!last_request_s_ && now_s - gap_known_s_ > kMatchTimeoutS) close(true);
    return std::nullopt;
  }
  if (last_request_s_) {
    const double since = std::max(*last_request_s_, last_progress_s_.value_or(*last_request_s_));
    if (now_s - since < kRetryAfterS) return std::nullopt;
  }
  if (quiet_requests_ >= kMaxQuietRequests) {
    close(true);
    return std::nullopt;
  }
  ++quiet_requests_;
  last_request_s_ = now_s;
  return Request{next_id_++, lowest_missing_, *gap_end_};
}

std::vector<VesselTruth> TruthGapFiller::release_held() {
  if (open_) return {};
  std::vector<VesselTruth> out = std::move(held_);
  held_.clear();
  return out;
}

void TruthGapFiller::close(bool gave_up) {
  open_ = false;
  gave_up_ = gave_up;
  have_.clear();
  have_.shrink_to_fit();
}

}  // namespace flotilla::gateway
