// Lockstep: the scenario's network faults on the links into one process (a vessel, or the plant),
// applied where that process takes the samples in, at simulated time. In lockstep every sample is
// delivered reliably (a lost one would stall the tick), so a fault cannot act on the wire: it acts
// on what the receiver is allowed to use. A sample of tick s crosses its link at mission time
// s / rate; the link's fault model (the same LinkFaultModel and per-link seed as the
// fault-injecting transport, stepped once per tick in order) decides whether it is lost and how
// late it arrives, in whole ticks: late = floor(delay / period). A vessel also loses the plant's
// samples of its own sensor_dropout windows (in real time the plant does not send them; in
// lockstep it must, or the tick would wait). Deterministic: the same scenario and seed give the
// same decisions in every run. Duplication changes nothing here (a second copy of a seen sample is
// not news); reordering is a hold-back, so an older sample that becomes usable after a newer one
// is ignored, as real time's out-of-order rejection does. Pure: no Fast DDS, no logging.
#pragma once

#include <cstdint>
#include <vector>

#include "harness/fault_timeline.hpp"
#include "harness/network_fault_schedule.hpp"
#include "harness/link_faults.hpp"

namespace flotilla {

class LockstepLinkFaults {
 public:
  static constexpr std::uint64_t kLost = ~std::uint64_t{0};

  // `own_endpoint`: the receiver (kFaultEndpointPlant or fault_endpoint_of_vessel(i)).
  LockstepLinkFaults(const FaultTimeline& timeline, std::int32_t own_endpoint, double duration_s,
                     double control_rate_hz, std::uint64_t seed);

  // How many ticks after it was sent the sample of tick `seq` from `source` (an endpoint) reaches
  // this process (0: on time), or kLost. Decided once per link and tick: call it in increasing seq
  // for each source (a repeat or an older seq is not drawn again and gets 0).
  std::uint64_t late_ticks(std::int32_t source, std::uint64_t seq);

  // Samples lost / delayed by at least one tick, so far, over every incoming link.
  std::uint64_t lost() const { return lost_; }
  std::uint64_t delayed() const { return delayed_; }

 private:
  struct IncomingLink {
    NetworkFaultSchedule schedule;  // of the source's outgoing links
    dds::faults::LinkFaultModel model;
    std::uint64_t active_mask = 0;  // timeline faults in force on this link at the last decision
    bool decided_any = false;
    std::uint64_t last_seq = 0;
  };
  bool sensor_dropped(double t_s) const;  // a sensor_dropout of this vessel active at t_s

  const FaultTimeline& timeline_;
  std::int32_t own_endpoint_;
  double duration_s_;
  double control_rate_hz_;
  std::int64_t period_ns_;
  std::vector<IncomingLink> links_;  // index: source endpoint
  std::uint64_t lost_ = 0;
  std::uint64_t delayed_ = 0;
};

}  // namespace flotilla
