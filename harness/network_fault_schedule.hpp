// The network faults of a scenario's timeline as one participant applies them: at mission time
// t, the spec of each of its outgoing links is the merge of every network fault active on that
// link at t (each kind sets only its own fields). Pure: no Fast DDS; the FaultTable it writes is
// read by the participant's fault-injecting transport (harness/).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "harness/fault_timeline.hpp"
#include "harness/fault_table.hpp"

namespace flotilla {

class NetworkFaultSchedule {
 public:
  // `source`: this participant's endpoint (kFaultEndpointPlant, kFaultEndpointGateway or
  // fault_endpoint_of_vessel(i)); `duration_s`: the run's, for faults without an end.
  NetworkFaultSchedule(const FaultTimeline& timeline, std::int32_t source, double duration_s);

  // The merged spec of source -> destination at mission time t_s.
  dds::faults::LinkFaultSpec spec_at(std::int32_t destination, double t_s) const;
  // Which network faults of the timeline are active at t_s (bit k: entry k), on any outgoing link
  // (destination < 0) or on the link to `destination`.
  std::uint64_t active_mask(double t_s, std::int32_t destination = -1) const;

  // Writes into `table` every outgoing link whose merged spec changed since the last call (all of
  // them at the first call); returns how many changed. Cheap when nothing changes: call it as
  // often as mission time advances.
  int apply(double t_s, dds::faults::FaultTable& table);

 private:
  const FaultTimeline& timeline_;
  std::int32_t source_;
  double duration_s_;
  // Which faults are active, as a bit set over the timeline, at the last apply (~0: never applied).
  std::uint64_t active_mask_ = ~std::uint64_t{0};
};

}  // namespace flotilla
