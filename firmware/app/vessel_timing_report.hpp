// The vessel's timing report (JSON, read by tools/flotilla timing): what the control thread
// measured (wake-up, compute, period, sample wait, allocations, page faults, its grant) and the
// comms' latencies (command sent, the transmit thread's cycle).
#pragma once

#include <string>

#include "common/rt/latency_histogram.hpp"
#include "firmware/executive/control_loop.hpp"

namespace flotilla {

struct VesselCommsTiming {
  const rt::LatencyHistogram* command_sent = nullptr;
  const rt::LatencyHistogram* transmit_cycle = nullptr;
  std::string durable_writes;  // where the checkpoints' fsyncs ran: writer_thread | transmit_thread
};

bool write_timing_report(const std::string& path, std::int32_t vessel_id, const ControlThreadReport& report,
                         const VesselCommsTiming& comms, double period_s, long rss_kib, int threads);

}  // namespace flotilla
