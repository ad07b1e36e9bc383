// Assembles the plant's ground truth into complete control ticks. The plant publishes one
// PlantTruth per vessel per control tick k (seq = k), and while the mission waits it repeats
// tick 0 (the initial state); samples of different vessels arrive interleaved or in batches per
// vessel, each vessel's in order. A tick is complete when every vessel 1..N has delivered its
// sample of that seq and every vessel has moved on to a later seq (or it is the final tick):
// until then a repeated sample replaces the held one, so tick 0 holds the mission's tick 0, not
// a waiting repeat. Complete ticks leave in seq order, vessel 1 first. When a newer tick
// completes, older incomplete ones are given up and their absent samples counted.
// Pure: the standard library and Eigen only (no Fast DDS), so it is unit-tested on its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "model/kinematics.hpp"

namespace flotilla::gateway {

// One vessel's ground truth at one control tick (the content of a PlantTruth sample).
struct VesselTruth {
  std::int32_t vessel_id = 0;  // 1..N
  std::uint64_t seq = 0;       // control tick k
  double stamp_s = 0.0;        // mission time k / control_rate_hz
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
  Vector3 tau_applied_n = Vector3::Zero();
  bool watchdog_tripped = false;
  std::uint64_t commands_saturated = 0;  // since the plant started
  std::uint8_t lost_cause = 0;           // 0: in the water (PlantTruth.lost_cause)
  double lost_stamp_s = 0.0;
  bool commands_heard = false;           // the plant has taken a command of this vessel (its link is up)
};

// Every vessel's truth at one tick, index i holding vessel i + 1.
struct CompleteTick {
  std::uint64_t seq = 0;
  std::vector<VesselTruth> vessels;
};

enum class TruthOutcome {
  kAccepted,     // held for its tick (which may have completed with it)
  kReplaced,     // replaced that vessel's held sample of that tick
  kTooOld,       // its tick was already completed or given up
  kBadVessel,    // vessel id outside 1..N
  kBeyondFinal,  // seq after the mission's final tick
};

class TruthAssembler {
 public:
  // `max_pending_ticks` bounds the memory: beyond it the oldest incomplete tick is given up.
  TruthAssembler(int vessel_count, std::uint64_t final_seq, std::size_t max_pending_ticks = 4096);

  TruthOutcome add(const VesselTruth& sample);

  // The next complete tick in seq order; false when none is ready.
  bool pop_complete(CompleteTick& out);

  // Samples that never arrived, in ticks before the newest complete one (or given up for memory).
  std::uint64_t samples_missing() const { return samples_missing_; }
  std::uint64_t ticks_incomplete() const { return ticks_incomplete_; }
  // The newest tick that completed (popped or not); empty before the first.
  std::optional<std::uint64_t> last_complete_seq() const { return last_complete_; }
  bool final_complete() const { return last_complete_.has_value() && *last_complete_ == final_seq_; }
  std::size_t pending_ticks() const { return pending_.size(); }
  int vessel_count() const { return vessel_count_; }
  std::uint64_t final_seq() const { return final_seq_; }

 private:
  struct Pending {
    std::vector<std::optional<VesselTruth>> vessels;
    int received = 0;
  };
  void release();                          // moves every complete tick to ready_
  void give_up_before(std::uint64_t seq);  // every unsettled tick older than seq

  int vessel_count_;
  std::uint64_t final_seq_;
  std::size_t max_pending_ticks_;
  std::map<std::uint64_t, Pending> pending_;
  std::vector<std::optional<std::uint64_t>> newest_seq_;  // per vessel
  std::deque<CompleteTick> ready_;
  std::optional<std::uint64_t> last_complete_;
  std::uint64_t next_unsettled_ = 0;  // the oldest tick neither completed nor given up
  std::uint64_t samples_missing_ = 0;
  std::uint64_t ticks_incomplete_ = 0;
};

// Which ticks become trajectory.csv rows: every multiple of the sample period and the final tick.
struct SampleSchedule {
  double control_rate_hz = 100.0;
  std::uint64_t stride = 50;  // ticks per sample period, >= 1
  std::uint64_t final_seq = 12000;

  static SampleSchedule make(double duration_s, double sample_period_s, double control_rate_hz);
  bool records(std::uint64_t seq) const { return seq % stride == 0 || seq == final_seq; }
  double time_s(std::uint64_t seq) const { return static_cast<double>(seq) / control_rate_hz; }
};

}  // namespace flotilla::gateway
