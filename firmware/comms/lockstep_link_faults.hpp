// Lockstep: the scenario's network faults on the links neighbour -> this vessel, applied where this
// vessel takes its neighbours' NavStates in, at simulated time. In lockstep every sample is
// delivered reliably (a lost one would stall the tick), so a fault cannot act on the wire: it acts
// on what the control law is allowed to see. The NavState of a neighbour's tick s crosses the link
// at mission time s / rate; the link's fault model (the same LinkFaultModel and per-link seed as
// the fault-injecting transport, stepped once per tick in order) decides whether it is lost and how
// late it arrives. A sample that survives with delay d is seen from tick s + 1 + floor(d / period)
// on (s + 1 without delay, as in a fault-free lockstep tick); the vessel uses the newest sample it
// can see. Deterministic: the same scenario and seed give the same decisions in every run.
// Duplication changes nothing here (a second copy of a seen sample is not news); reordering is a
// hold-back, so an older sample that becomes visible after a newer one is ignored, as real time's
// out-of-order rejection does. Pure: no Fast DDS, no logging.
#pragma once

#include <cstdint>
#include <vector>

#include "common/config/fault_timeline.hpp"
#include "common/config/network_fault_schedule.hpp"
#include "common/dds/fault_injection/link_faults.hpp"

namespace flotilla {

class LockstepLinkFaults {
 public:
  static constexpr std::uint64_t kLost = ~std::uint64_t{0};

  LockstepLinkFaults(const FaultTimeline& timeline, std::int32_t own_vessel_id, double duration_s,
                     double control_rate_hz, std::uint64_t seed);

  // The tick from which the NavState of `neighbour`'s tick `seq` is visible to this vessel, or
  // kLost. Decided once per neighbour and tick: call it in increasing seq for each neighbour (a
  // repeat or an older seq gets the first answer's rule again without drawing: seq + 1).
  std::uint64_t visible_from_tick(std::int32_t neighbour, std::uint64_t seq);

  // Samples of the neighbour's ticks that were lost / delayed by at least one tick, so far.
  std::uint64_t lost() const { return lost_; }
  std::uint64_t delayed() const { return delayed_; }

 private:
  struct IncomingLink {
    NetworkFaultSchedule schedule;  // of the neighbour's outgoing links
    dds::faults::LinkFaultModel model;
    std::uint64_t active_mask = 0;  // timeline faults in force on this link at the last decision
    bool decided_any = false;
    std::uint64_t last_seq = 0;
  };

  const FaultTimeline& timeline_;
  std::int32_t own_endpoint_;
  double duration_s_;
  double control_rate_hz_;
  std::int64_t period_ns_;
  std::vector<IncomingLink> links_;  // index: neighbour vessel id (0 unused)
  std::uint64_t lost_ = 0;
  std::uint64_t delayed_ = 0;
};

}  // namespace flotilla
