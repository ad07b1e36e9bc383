// The plant's recent ground truth, kept for a gateway that rejoins and asks for the ticks it
// missed (truth_replay_server.hpp). One slot per (tick modulo `ticks`, vessel), allocated once:
// adding never allocates, a tick overwrites the one `ticks` before it, and the repeats of tick 0
// while the mission waits overwrite each other. Thread-safe (the truth thread adds, the replay
// thread copies). Sample: PlantTruth, or anything with seq() and vessel_id() (the unit test).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

namespace flotilla::plant {

template <typename Sample>
class TruthHistory {
 public:
  TruthHistory(std::vector<std::int32_t> vessel_ids, std::uint64_t ticks)
      : ids_(std::move(vessel_ids)), ticks_(std::max<std::uint64_t>(ticks, 1)), slots_(ticks_ * ids_.size()),
        filled_(slots_.size(), false) {}

  void add(const Sample& sample) {
    const std::size_t vessel = index_of(sample.vessel_id());
    if (vessel == ids_.size()) return;
    const std::size_t slot = static_cast<std::size_t>(sample.seq() % ticks_) * ids_.size() + vessel;
    std::lock_guard<std::mutex> lock(mutex_);
    slots_[slot] = sample;
    filled_[slot] = true;
    if (!any_ || sample.seq() > newest_) newest_ = sample.seq();
    any_ = true;
  }

  // The ticks a request may ask for: at most `ticks` ending at the newest added; false if empty.
  bool held_range(std::uint64_t& oldest, std::uint64_t& newest) const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!any_) return false;
    newest = newest_;
    oldest = newest_ >= ticks_ ? newest_ - ticks_ + 1 : 0;
    return true;
  }

  // Appends the samples held of ticks first..last (in tick order, vessels in the order given at
  // construction), at most `max_ticks` ticks of them, to `out`; returns the tick after the last
  // one looked at (last + 1 when the range is done).
  std::uint64_t copy(std::uint64_t first, std::uint64_t last, std::uint64_t max_ticks, std::vector<Sample>& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::uint64_t seq = first;
    for (; seq <= last && seq - first < max_ticks; ++seq) {
      const std::size_t base = static_cast<std::size_t>(seq % ticks_) * ids_.size();
      for (std::size_t v = 0; v < ids_.size(); ++v) {
        if (filled_[base + v] && slots_[base + v].seq() == seq) out.push_back(slots_[base + v]);
      }
    }
    return seq;
  }

  std::uint64_t ticks() const { return ticks_; }
  std::size_t vessel_count() const { return ids_.size(); }

 private:
  std::size_t index_of(std::int32_t vessel_id) const {
    return static_cast<std::size_t>(std::find(ids_.begin(), ids_.end(), vessel_id) - ids_.begin());
  }

  std::vector<std::int32_t> ids_;
  std::uint64_t ticks_;
  mutable std::mutex mutex_;
  std::vector<Sample> slots_;
  std::vector<bool> filled_;
  std::uint64_t newest_ = 0;
  bool any_ = false;
};

}  // namespace flotilla::plant
