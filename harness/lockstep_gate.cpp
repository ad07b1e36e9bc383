#include "harness/lockstep_gate.hpp"

#include <spdlog/spdlog.h>

#include <limits>

#include "flotilla.h"

namespace flotilla {

LockstepGate::LockstepGate(std::int32_t vessel_id, std::int64_t period_ns, std::int64_t timeout_ns,
                           std::unique_ptr<LockstepLinkFaults> faults, const Neighbourhood& neighbourhood,
                           std::uint64_t silent_after_ticks)
    : vessel_id_(vessel_id), period_ns_(period_ns), timeout_ns_(timeout_ns), faults_(std::move(faults)),
      neighbourhood_(neighbourhood), silent_after_ticks_(silent_after_ticks) {}

std::int64_t LockstepGate::arrival_ns(std::int32_t source, std::uint64_t seq) const {
  const std::uint64_t late = faults_ ? faults_->late_ticks(source, seq) : 0;
  if (late == LockstepLinkFaults::kLost) return std::numeric_limits<std::int64_t>::max();
  const std::uint64_t tick = seq > std::numeric_limits<std::uint64_t>::max() - late ? std::numeric_limits<std::uint64_t>::max()
                                                                                    : seq + late;
  return ticks_to_ns(tick, period_ns_);
}

void LockstepGate::on_sensor(const SensorSample& sample, bool new_tick, std::int64_t now_ns) {
  if (new_tick && tick_pending_ && sensor_.mission_running) {
    // The plant gave up on the pending tick and sent the next: the pending one is never stepped,
    // so this vessel's NavState of it never exists (neighbours_at_tick accepts a newer one).
    ++overtaken_;
    spdlog::warn("tick {} overtaken by tick {} before its neighbour states came", sensor_.seq, sample.seq);
  }
  sensor_ = sample;
  if (new_tick || !tick_pending_) pending_since_ns_ = now_ns;  // a repeat keeps the timer
  tick_pending_ = true;
  if (new_tick && sample.mission_running) own_.add(OwnSample{sample, arrival_ns(kFaultEndpointPlant, sample.seq)});
}

void LockstepGate::on_neighbour(const NeighbourSample& sample) {
  if (sample.vessel_id < 1 || sample.vessel_id > kMaxVessels) return;
  History<NeighbourSample>& history = neighbours_[static_cast<std::size_t>(sample.vessel_id)];
  const NeighbourSample* latest = history.latest();
  if (latest != nullptr && sample.seq < latest->seq) {  // delivered after a newer one: the first of its seq counts
    for (int k = 0; k < history.size(); ++k) {
      if (history.samples[static_cast<std::size_t>(k)].seq == sample.seq) return;
    }
  }
  history.add(sample);
}

NeighbourSnapshot LockstepGate::latest_snapshot() const {
  NeighbourSnapshot snapshot;
  for (int id = 1; id <= kMaxVessels && snapshot.count < kMaxNeighbours; ++id) {
    const NeighbourSample* s = neighbours_[static_cast<std::size_t>(id)].latest();
    if (s != nullptr) snapshot.entries[static_cast<std::size_t>(snapshot.count++)] = *s;
  }
  return snapshot;
}

// The newest own sample that has reached the vessel by the tick (received_ns: when it did).
SensorSample LockstepGate::own_sample_at_tick(std::int64_t tick_ns) {
  for (int k = 0; k < own_.size(); ++k) {
    const OwnSample& candidate = own_.samples[static_cast<std::size_t>(k)];
    if (candidate.arrival_ns <= tick_ns && (!own_visible_ || candidate.sample.seq > own_visible_->seq)) {
      own_visible_ = candidate.sample;
      own_visible_->received_ns = candidate.arrival_ns;
    }
  }
  SensorSample own = sensor_;
  if (own_visible_) {
    own = *own_visible_;
  } else {
    own.received_ns = tick_ns - 10'000'000'000LL;  // nothing usable yet: stale by construction
  }
  own.tick = sensor_.seq;
  return own;
}

bool LockstepGate::awaited(const NeighbourSample* latest, std::uint64_t needed) const {
  if (!neighbourhood_.limited()) return true;
  if (latest == nullptr || latest->seq + silent_after_ticks_ < needed) return false;  // silent, or out of range
  return Neighbourhood::within(latest->eta(0) - sensor_.eta(0), latest->eta(1) - sensor_.eta(1),
                               neighbourhood_.gate_radius_m());
}

bool LockstepGate::neighbours_at_tick(const MissionSnapshot& mission, NeighbourSnapshot& snapshot) {
  bool complete = true;
  const std::uint64_t needed = sensor_.seq > 0 ? sensor_.seq - 1 : 0;
  const std::int64_t needed_ns = ticks_to_ns(needed, period_ns_);  // NavStates reached by then
  for (int id = 1; id <= mission.vessel_count; ++id) {
    if (id == vessel_id_) continue;
    const History<NeighbourSample>& history = neighbours_[static_cast<std::size_t>(id)];
    // NavState k - 1 itself. A newer one stands in for it only once the tick has waited its
    // timeout (counted): a neighbour whose tick k - 1 was overtaken (on_sensor) never sends k - 1,
    // but one that did may have its k delivered first (seen on a loaded machine: taking the newer
    // one at once made a run differ from the offline one without any timeout). A limited
    // neighbourhood takes a newer one at once, as the middleware's filter may have withheld k - 1
    // (evaluated by the writer on a centre of this vessel's that had not reached it yet), and waits
    // only for the vessels heard within the last silent_after ticks, last within its gate radius:
    // the others cannot be within the law's table radius at this tick, and the middleware does
    // not deliver them (a vessel's start, heard before the mission, is long stale once the fleet
    // has moved).
    bool has_needed = !awaited(history.latest(), needed);
    bool has_newer = false;
    for (int k = 0; k < history.size(); ++k) {
      const std::uint64_t seq = history.samples[static_cast<std::size_t>(k)].seq;
      has_needed = has_needed || seq == needed || (seq > needed && neighbourhood_.limited());
      has_newer = has_newer || seq > needed;
    }
    if (!has_needed) {
      if (complete) first_missing_ = id;
      complete = false;
      if (!has_newer) continue;  // at the timeout: left out; with a newer one: its older visible state
    }
    std::optional<NeighbourSample>& seen = visible_[static_cast<std::size_t>(id)];
    for (int k = 0; k < history.size(); ++k) {
      const NeighbourSample& candidate = history.samples[static_cast<std::size_t>(k)];
      if (candidate.received_ns <= needed_ns && (!seen || candidate.seq > seen->seq)) seen = candidate;
    }
    if (seen) snapshot.entries[static_cast<std::size_t>(snapshot.count++)] = *seen;
  }
  return complete;
}

// The tick's inputs are the own SensorState k and each neighbour's NavState max(k - 1, 0). The
// tick waits for them to arrive (they are never lost on the wire), then the control law gets the
// newest sample of each it may use at tick k. The wait is at most half the plant's (the
// harness passes it), so that a vessel that waited for a late neighbour still answers the plant
// before the plant gives up on the tick.
bool LockstepGate::release(const MissionSnapshot& mission, std::int64_t now_ns, SensorSample& sensor,
                           NeighbourSnapshot& neighbours) {
  if (!tick_pending_) return false;
  const bool running = sensor_.mission_running && mission.valid && mission.state == msg::kMissionRunning;
  // The plant's first running sample can come before the gateway's running command (two paths):
  // wait for the command, or the tick would be stepped as waiting and never answered.
  bool complete = !(sensor_.mission_running && (!mission.valid || mission.state == msg::kMissionWaiting));
  const std::int64_t tick_ns = ticks_to_ns(sensor_.seq, period_ns_);
  NeighbourSnapshot snapshot;
  SensorSample own = sensor_;  // while waiting: the sample as it came, fresh at its tick
  own.tick = sensor_.seq;
  own.received_ns = tick_ns;
  if (!running) {
    snapshot = latest_snapshot();
  } else {
    own = own_sample_at_tick(tick_ns);
    complete = neighbours_at_tick(mission, snapshot) && complete;
  }
  if (!complete && now_ns - pending_since_ns_ < timeout_ns_) return false;
  if (!complete) {
    ++timeouts_;
    spdlog::warn("tick {}: {} of {} neighbour states{} after the lockstep timeout", sensor_.seq, snapshot.count,
                 mission.vessel_count - 1,
                 running ? " (vessel " + std::to_string(first_missing_) + "'s missing)" : ", no running mission");
  }
  sensor = own;
  neighbours = snapshot;
  tick_pending_ = false;
  return true;
}

}  // namespace flotilla
