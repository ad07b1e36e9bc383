#include "firmware/app/vessel_timing_report.hpp"

#include <fstream>

#include "common/results/json_text.hpp"
#include "common/results/timing_json.hpp"

namespace flotilla {
namespace {

// The control thread's time-stamped overruns and late wake-ups (CLOCK_MONOTONIC ns), in the
// order they happened, for the report's attribution to the stalls that the baselines saw.
void write_timing_events(std::ofstream& file, const ControlThreadReport& r) {
  file << ",\n \"late_wakeup_threshold_us\": " << json_number(static_cast<double>(r.late_wakeup_threshold_ns) * 1e-3)
       << ", \"events_capacity\": " << TimingEventLog::kCapacity << ", \"events_dropped\": " << r.events.dropped()
       << ", \"events_dropped_overruns\": " << r.events.dropped_overruns() << ",\n \"events\": [";
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const rt::TimingEvent& e = r.events[k];
    const char* kind = e.kind == rt::TimingEventKind::kOverrun ? "overrun" : "late_wakeup";
    file << (k ? ",\n  " : "") << "{\"kind\": \"" << kind << "\", \"t_ns\": " << e.t_ns << ", \"late_ns\": " << e.late_ns << ", \"missed\": " << e.missed << "}";
  }
  file << "]";
}

}  // namespace

bool write_timing_report(const std::string& path, std::int32_t vessel_id, const ControlThreadReport& r,
                         const VesselCommsTiming& comms, double period_s, long rss_kib, int threads) {
  std::ofstream file(path);
  if (!file) return false;
  file << "{\"vessel\": " << vessel_id << ", \"clock\": " << (r.lockstep ? "\"lockstep\"" : "\"realtime\"")
       << ", \"cycles\": " << r.stats.cycles << ", \"warmup_cycles\": " << r.warmup_cycles
       << ", \"measured_cycles\": " << r.measured_cycles << ", \"overruns\": " << r.stats.overruns
       << ", \"control_thread_allocations\": " << r.allocations.allocations
       << ", \"control_thread_frees\": " << r.allocations.frees
       << ", \"control_thread_minor_faults\": " << r.page_faults.minor
       << ", \"control_thread_major_faults\": " << r.page_faults.major << ", \"rss_kib\": " << rss_kib
       << ", \"threads\": " << threads << ",\n \"granted\": {\"memory_locked\": " << (r.grant.memory_locked ? "true" : "false")
       << ", \"fifo\": " << (r.grant.fifo ? "true" : "false") << ", \"fifo_priority\": " << r.grant.fifo_priority
       << ", \"pinned\": " << (r.grant.pinned ? "true" : "false") << ", \"cpu\": " << r.grant.cpu
       << ", \"stack_prefaulted\": " << (r.grant.stack_prefaulted ? "true" : "false") << ", \"warnings\": [";
  for (std::size_t k = 0; k < r.grant.warnings.size(); ++k) file << (k ? ", " : "") << json_string(r.grant.warnings[k]);
  file << "]},\n \"wakeup_latency_us\": " << histogram_json(r.wakeup_latency)
       << ",\n \"compute_us\": " << histogram_json(r.compute_time)
       << ",\n \"period_us\": " << histogram_json(r.period)
       << ",\n \"sample_wait_us\": " << histogram_json(r.sample_wait)
       << ",\n \"sensor_delivery_us\": " << histogram_json(r.sensor_delivery)
       << ",\n \"command_sent_us\": " << histogram_json(*comms.command_sent)
       << ",\n \"transmit_cycle_us\": " << histogram_json(*comms.transmit_cycle)
       << ", \"durable_writes\": " << json_string(comms.durable_writes)
       << ", \"sample_wait_timeouts\": " << r.sample_wait_timeouts
       << ",\n \"compute_window_s\": " << json_number(static_cast<double>(r.cycles_per_window) * period_s)
       << ", \"compute_windows_us\": [";
  for (std::size_t k = 0; k < r.compute_window_count; ++k) {
    file << (k ? ", " : "") << "[" << json_number(r.compute_windows[k].mean_us) << ", "
         << json_number(r.compute_windows[k].max_us) << "]";
  }
  file << "]";
  write_timing_events(file, r);
  file << "}\n";
  return static_cast<bool>(file);
}

}  // namespace flotilla
