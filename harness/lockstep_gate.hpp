// Lockstep's tick gate for one vessel: the plant's SensorState k releases tick k once every
// awaited neighbour's NavState k - 1 (or a newer one) is in, or after the timeout with those that
// are (awaited: every vessel of the mission, or with a limited neighbourhood those recently heard
// nearby; firmware/executive/neighbourhood.hpp). The
// samples the control law may use at tick k follow from the link faults at simulated time
// (LockstepLinkFaults): without faults exactly those, with faults possibly older ones, or none.
// Fixed capacity: the last kDepth samples of each source.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "firmware/executive/mailboxes.hpp"
#include "firmware/executive/neighbourhood.hpp"
#include "harness/lockstep_link_faults.hpp"

namespace flotilla {

class LockstepGate {
 public:
  static constexpr int kDepth = 64;  // network delays up to kDepth - 2 ticks

  // faults: on this vessel's incoming links (null: none). neighbourhood: whom a tick waits for
  // (limited: the vessels heard within the last silent_after_ticks, last within its gate radius;
  // otherwise every vessel of the mission).
  LockstepGate(std::int32_t vessel_id, std::int64_t period_ns, std::int64_t timeout_ns,
               std::unique_ptr<LockstepLinkFaults> faults, const Neighbourhood& neighbourhood = Neighbourhood{},
               std::uint64_t silent_after_ticks = 10);

  // The mission time (ns) at which a sample of tick `seq` from endpoint `source` reaches this
  // vessel: sent at seq x period, later by the link's delay; never (INT64_MAX) if it is lost.
  std::int64_t arrival_ns(std::int32_t source, std::uint64_t seq) const;
  void on_sensor(const SensorSample& sample, bool new_tick, std::int64_t now_ns);
  void on_neighbour(const NeighbourSample& sample);
  // now_ns: the wall clock, for the timeout. True when released (sensor, neighbours filled).
  bool release(const MissionSnapshot& mission, std::int64_t now_ns, SensorSample& sensor, NeighbourSnapshot& neighbours);

  std::uint64_t timeouts() const { return timeouts_; }
  // Ticks never stepped: the plant's next SensorState came while they waited.
  std::uint64_t overtaken() const { return overtaken_; }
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
  // Whether a tick that needs NavState `needed` waits for the neighbour whose newest NavState is
  // `latest` (null: none yet).
  bool awaited(const NeighbourSample* latest, std::uint64_t needed) const;

  std::int32_t vessel_id_;
  std::int64_t period_ns_;
  std::int64_t timeout_ns_;
  std::unique_ptr<LockstepLinkFaults> faults_;
  Neighbourhood neighbourhood_;
  std::uint64_t silent_after_ticks_;
  SensorSample sensor_;  // the newest own sample accepted
  bool tick_pending_ = false;
  std::int64_t pending_since_ns_ = 0;
  History<OwnSample> own_;  // running: the own samples with their arrival times
  std::optional<SensorSample> own_visible_;
  std::array<History<NeighbourSample>, kMaxVessels + 1> neighbours_{};  // by vessel id
  std::array<std::optional<NeighbourSample>, kMaxVessels + 1> visible_{};
  std::uint64_t timeouts_ = 0;
  int first_missing_ = 0;  // the lowest id whose NavState the last incomplete tick waited for
  std::uint64_t overtaken_ = 0;
};

}  // namespace flotilla
