// Lockstep's tick gate for one vessel: the plant's SensorState k releases tick k once every
// neighbour's NavState k - 1 is in (or after the lockstep timeout with those that are). The
// samples the control law may use at tick k follow from the link faults at simulated time
// (LockstepLinkFaults): without faults exactly those, with faults possibly older ones, or none.
// Fixed capacity: the last kDepth samples of each source.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "firmware/executive/mailboxes.hpp"
#include "harness/lockstep_link_faults.hpp"

namespace flotilla {

class LockstepGate {
 public:
  static constexpr int kDepth = 64;  // network delays up to kDepth - 2 ticks

  // faults: on this vessel's incoming links (null: none).
  LockstepGate(std::int32_t vessel_id, std::int64_t period_ns, std::int64_t timeout_ns,
               std::unique_ptr<LockstepLinkFaults> faults);

  // The mission time (ns) at which a sample of tick `seq` from endpoint `source` reaches this
  // vessel: sent at seq x period, later by the link's delay; never (INT64_MAX) if it is lost.
  std::int64_t arrival_ns(std::int32_t source, std::uint64_t seq) const;
  void on_sensor(const SensorSample& sample, bool new_tick, std::int64_t now_ns);
  void on_neighbour(const NeighbourSample& sample);
  // now_ns: the wall clock, for the timeout. True when released (sensor, neighbours filled).
  bool release(const MissionSnapshot& mission, std::int64_t now_ns, SensorSample& sensor, NeighbourSnapshot& neighbours);

  std::uint64_t timeouts() const { return timeouts_; }
  const LockstepLinkFaults* faults() const { return faults_.get(); }

 private:
  template <typename Sample>
  struct History {
    std::array<Sample, kDepth> samples{};
    int count = 0;
    void add(const Sample& s) { samples[static_cast<std::size_t>(count++ % kDepth)] = s; }
    int size() const { return count < kDepth ? count : kDepth; }
    const Sample* latest() const { return count == 0 ? nullptr : &samples[static_cast<std::size_t>((count - 1) % kDepth)]; }
  };
  struct OwnSample {
    SensorSample sample;
    std::int64_t arrival_ns = 0;
  };
  SensorSample own_sample_at_tick(std::int64_t tick_ns);
  // Fills the neighbours usable at the tick; false if one's NavState of the previous tick is missing.
  bool neighbours_at_tick(const MissionSnapshot& mission, NeighbourSnapshot& snapshot);
  NeighbourSnapshot latest_snapshot() const;

  std::int32_t vessel_id_;
  std::int64_t period_ns_;
  std::int64_t timeout_ns_;
  std::unique_ptr<LockstepLinkFaults> faults_;
  SensorSample sensor_;  // the newest own sample accepted
  bool tick_pending_ = false;
  std::int64_t pending_since_ns_ = 0;
  History<OwnSample> own_;  // running: the own samples with their arrival times
  std::optional<SensorSample> own_visible_;
  std::array<History<NeighbourSample>, kMaxVessels + 1> neighbours_{};  // by vessel id
  std::array<std::optional<NeighbourSample>, kMaxVessels + 1> visible_{};
  std::uint64_t timeouts_ = 0;
  std::uint64_t last_timeout_warned_ = 0;
};

}  // namespace flotilla
