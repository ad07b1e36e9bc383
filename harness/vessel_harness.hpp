// The simulation harness's side of a vessel (firmware/comms/vessel_harness.hpp is the interface
// the vessel's comms sees): the network fault schedule of its outgoing links in real time (the
// fault-injecting transport), and in lockstep the tick gate with the link faults of its incoming
// links at simulated time. Built by firmware/app/harness_link.cpp, only with FLOTILLA_HARNESS=ON.
#pragma once

#include <memory>
#include <string>

#include "firmware/comms/vessel_harness.hpp"
#include "firmware/executive/neighbourhood.hpp"
#include "harness/fault_timeline.hpp"

namespace flotilla {

// The harness's slice of the scenario for one vessel.
struct VesselHarnessConfig {
  std::int32_t vessel_id = 1;
  bool lockstep = false;
  bool network_namespaces = false;  // then nftables applies the network faults, not the transport
  FaultTimeline faults;
  double duration_s = 0.0;
  double control_rate_hz = 100.0;
  std::int64_t period_ns = 10'000'000;
  std::uint64_t fault_seed = 1;
  double lockstep_timeout_ms = 5000.0;
  Neighbourhood neighbourhood;  // lockstep: whom a tick waits for
  double nav_timeout_ms = 100.0;  // a neighbour not heard for this long is silent: not waited for (limited)
  // JSON lines of when the network faults on this vessel's outgoing links started and ended at its
  // mission time (harness/fault_record.hpp); empty: none.
  std::string fault_record_path;
};

std::unique_ptr<VesselHarness> make_vessel_harness(const VesselHarnessConfig& config);

}  // namespace flotilla
