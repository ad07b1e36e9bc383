// The vessel's comms slice of the scenario (built by common/config/vessel_slice.cpp): its DDS
// domain and transport, what it may know of the fleet (how many vessels, for the participant
// peers), its rates and its validation limits. Nothing of the plant, the other vessels' poses or
// the faults.
#pragma once

#include <cstdint>
#include <string>

#include "firmware/comms/sample_validation.hpp"
#include "firmware/executive/neighbourhood.hpp"

namespace flotilla {

struct VesselCommsConfig {
  std::int32_t vessel_id = 1;
  std::uint32_t domain_id = 0;
  std::string transport = "both";    // shm | udp | both
  std::string security_dir;          // DDS Security's key folder (identity "vessel_<id>"); empty: off
  bool network_namespaces = false;   // each process a host of its own (tools/netns)
  bool discovery_server = false;     // fleet.discovery: server (the fleet's discovery servers' client)
  int vessels_per_host = 1;          // fleet.vessels_per_host (namespaces: the hosts' addresses)
  std::size_t fleet_vessel_count = 1;  // the fleet's participants to discover (namespaces)
  // Limited: the NavState reader filters in the middleware (writer side) to the vessels within the
  // filter radius of a centre that follows this vessel (firmware/executive/neighbourhood.hpp).
  Neighbourhood neighbourhood;
  bool lockstep = false;
  double telemetry_rate_hz = 5.0;
  std::uint64_t warmup_cycles = 100;  // command-sent latency is counted after these
  ValidationLimits limits;
  // Theta_hat checkpoint: once per checkpoint_period_s of mission time while a mission runs
  // (empty path: none). On the writer thread (firmware/storage), or, as the measured baseline of
  // the timing report only, on the transmit thread itself.
  std::string checkpoint_path;
  double checkpoint_period_s = 1.0;
  bool checkpoint_on_transmit_thread = false;
};

}  // namespace flotilla
