// The ticks a rejoining gateway missed while it was gone, asked of the plant and put into the
// record ahead of the live ticks that arrive meanwhile.
//
// The gap starts at the first tick the journal did not complete and ends before the first live
// tick this gateway receives. Until it is filled, live samples are held back (the TruthAssembler
// would give up every older tick as soon as a newer one completed); replayed samples of the gap go
// into the record as they come. The gap closes when every vessel's sample of every tick in it has
// come (replayed, or live: a vessel's first live tick may be older than another's), or when the
// plant has sent nothing new for kMaxQuietRequests requests in a row (those ticks are then counted
// missing by the assembler), or when more than kMaxHeldSamples live samples wait, or when the
// plant's replay endpoints are still not matched kMatchTimeoutS after the gap became known. Then the held
// live samples are released in their order of arrival.
// Pure: the standard library only (no Fast DDS), so it is unit-tested on its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "gateway/recording/truth_assembler.hpp"

namespace flotilla::gateway {

class TruthGapFiller {
 public:
  static constexpr double kRetryAfterS = 1.0;           // no new sample of the gap for this long: ask again
  static constexpr int kMaxQuietRequests = 5;           // requests in a row that brought nothing new
  static constexpr std::size_t kMaxHeldSamples = 1u << 20;  // 64 vessels for 160 s at 100 Hz
  static constexpr double kMatchTimeoutS = 5.0;  // the plant's replay endpoints unmatched this long: give up

  struct Request {
    std::uint32_t id = 0;
    std::uint64_t first_seq = 0;
    std::uint64_t last_seq = 0;
  };

  enum class Live { kRecord, kHeld };

  TruthGapFiller(int vessel_count, std::uint64_t first_missing_seq);

  // A live sample: kRecord to put it into the record now (it fills the gap or the gap is closed),
  // kHeld if it waits for the gap (release_held() hands it back).
  Live on_live(const VesselTruth& sample, double now_s);
  // A replayed sample: true if it is new in the gap (to be put into the record).
  bool on_replayed(const VesselTruth& sample, double now_s);
  // The request to send now, if one is due; `can_send` false (the plant's request reader is not
  // matched yet) postpones it without counting it.
  std::optional<Request> request_due(double now_s, bool can_send);

  bool open() const { return open_; }
  // Once closed: the held live samples, in arrival order (moved out; empty afterwards).
  std::vector<VesselTruth> release_held();

  // The gap [first_seq, last_seq] (known once the first live sample came).
  std::optional<std::uint64_t> last_seq() const { return gap_end_; }
  std::uint64_t first_seq() const { return first_; }
  std::uint64_t samples_filled() const { return filled_; }
  std::uint64_t samples_missing() const { return missing_; }
  std::uint32_t requests_sent() const { return next_id_ - 1; }
  bool gave_up() const { return gave_up_; }

 private:
  bool note(const VesselTruth& sample, double now_s);  // true if new in the gap
  void close(bool gave_up);

  int vessel_count_;
  std::uint64_t first_;
  std::optional<std::uint64_t> gap_end_;
  std::vector<bool> have_;  // (seq - first_) * vessel_count_ + vessel_id - 1
  std::uint64_t filled_ = 0;
  std::uint64_t missing_ = 0;
  std::uint64_t lowest_missing_ = 0;  // no sample of a tick below it is missing
  std::vector<VesselTruth> held_;
  bool open_ = true;
  bool gave_up_ = false;
  std::uint32_t next_id_ = 1;
  double gap_known_s_ = 0.0;
  std::optional<double> last_request_s_;
  std::optional<double> last_progress_s_;
  int quiet_requests_ = 0;  // requests since the last new sample
};

}  // namespace flotilla::gateway
