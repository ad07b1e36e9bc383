#include "firmware/app/vessel_timing_report.hpp"

#include <cmath>
#include <fstream>

#include "common/results/timing_json.hpp"

namespace flotilla {
namespace {

using nlohmann::ordered_json;

ordered_json number(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

// The control thread's time-stamped overruns and late wake-ups (CLOCK_MONOTONIC ns), in the
// order they happened, for the report's attribution to the stalls that the baselines saw.
void add_timing_events(ordered_json& doc, const ControlThreadReport& r) {
  doc["late_wakeup_threshold_us"] = number(static_cast<double>(r.late_wakeup_threshold_ns) * 1e-3);
  doc["events_capacity"] = TimingEventLog::kCapacity;
  doc["events_dropped"] = r.events.dropped();
  doc["events_dropped_overruns"] = r.events.dropped_overruns();
  ordered_json events = ordered_json::array();
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const rt::TimingEvent& e = r.events[k];
    events.push_back({{"kind", e.kind == rt::TimingEventKind::kOverrun ? "overrun" : "late_wakeup"},
                      {"t_ns", e.t_ns},
                      {"late_ns", e.late_ns},
                      {"missed", e.missed}});
  }
  doc["events"] = events;
}

}  // namespace

bool write_timing_report(const std::string& path, std::int32_t vessel_id, const ControlThreadReport& r,
                         const VesselCommsTiming& comms, double period_s, long rss_kib, int threads) {
  std::ofstream file(path);
  if (!file) return false;
  ordered_json doc = {{"vessel", vessel_id},
                      {"clock", r.lockstep ? "lockstep" : "realtime"},
                      {"cycles", r.stats.cycles},
                      {"warmup_cycles", r.warmup_cycles},
                      {"measured_cycles", r.measured_cycles},
                      {"overruns", r.stats.overruns},
                      {"control_thread_allocations", r.allocations.allocations},
                      {"control_thread_frees", r.allocations.frees},
                      {"control_thread_minor_faults", r.page_faults.minor},
                      {"control_thread_major_faults", r.page_faults.major},
                      {"rss_kib", rss_kib},
                      {"threads", threads},
                      {"granted", {{"memory_locked", r.grant.memory_locked},
                                   {"fifo", r.grant.fifo},
                                   {"fifo_priority", r.grant.fifo_priority},
                                   {"pinned", r.grant.pinned},
                                   {"cpu", r.grant.cpu},
                                   {"stack_prefaulted", r.grant.stack_prefaulted},
                                   {"warnings", r.grant.warnings}}},
                      {"wakeup_latency_us", histogram_json(r.wakeup_latency)},
                      {"compute_us", histogram_json(r.compute_time)},
                      {"period_us", histogram_json(r.period)},
                      {"sample_wait_us", histogram_json(r.sample_wait)},
                      {"sensor_delivery_us", histogram_json(r.sensor_delivery)},
                      {"command_sent_us", histogram_json(*comms.command_sent)},
                      {"transmit_cycle_us", histogram_json(*comms.transmit_cycle)},
                      {"durable_writes", comms.durable_writes},
                      {"sample_wait_timeouts", r.sample_wait_timeouts},
                      {"compute_window_s", number(static_cast<double>(r.cycles_per_window) * period_s)}};
  ordered_json windows = ordered_json::array();
  for (std::size_t k = 0; k < r.compute_window_count; ++k) {
    windows.push_back({number(r.compute_windows[k].mean_us), number(r.compute_windows[k].max_us)});
  }
  doc["compute_windows_us"] = windows;
  add_timing_events(doc, r);
  file << doc.dump() << '\n';
  return static_cast<bool>(file);
}

}  // namespace flotilla
