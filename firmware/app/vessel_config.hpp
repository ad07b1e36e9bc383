// Everything one vessel computer is handed (its slice of the scenario, built by
// common/config/vessel_slice.cpp): the executive's configuration (own id, gains, rates, timeouts,
// actuator limits, what it knows of the formation comes with the mission over DDS), the comms'
// (DDS, validation limits, rates), the control thread's real-time set-up and the storage paths.
#pragma once

#include <cstdint>
#include <string>

#include "common/rt/realtime_setup.hpp"
#include "firmware/comms/vessel_comms_config.hpp"
#include "firmware/executive/vessel_executive.hpp"

namespace flotilla {

struct VesselLoopConfig {
  std::int64_t period_ns = 10'000'000;
  bool lockstep = false;
  bool phase_lock = true;
  std::int64_t phase_lead_ns = 0;       // this vessel's, with its stagger
  std::int64_t max_sample_wait_ns = 0;
  rt::RealtimeRequest realtime;          // the control thread
  rt::RealtimeRequest comms_realtime;    // the DDS and comms threads
  std::uint64_t warmup_cycles = 100;
};

struct VesselConfig {
  ExecutiveConfig executive;
  VesselCommsConfig comms;
  VesselLoopConfig loop;
  std::string record_path;  // the tick record (empty: none)
};

}  // namespace flotilla
