#include "firmware/executive/control_loop.hpp"

#include <algorithm>

namespace flotilla {

void ControlLoop::step_once(std::int64_t now_ns) noexcept {
  mailboxes_.sensor.read(sensor_);
  mailboxes_.neighbours.read(neighbours_);
  mailboxes_.mission.read(mission_);
  const StepReport report = executive_.step(sensor_, neighbours_, mission_, now_ns);
  mailboxes_.report.write(report);
  mailboxes_.report_ready.post();
}

std::int64_t ControlLoop::phase_correction_ns(std::int64_t wake_ns) const noexcept {
  if (phase_lead_ns_ <= 0 || !sensor_.valid || sensor_.plant_send_ns <= 0) return 0;
  // Where this cycle started relative to the sample's send time plus the lead, wrapped to half a period.
  std::int64_t error_ns = (wake_ns - sensor_.plant_send_ns - phase_lead_ns_) % period_ns_;
  if (error_ns > period_ns_ / 2) error_ns -= period_ns_;
  if (error_ns < -period_ns_ / 2) error_ns += period_ns_;
  // Steer half the error per cycle, at most a quarter period: converges in a few cycles, and a
  // late or jittered sample moves the phase only a little.
  return std::clamp(-error_ns / 2, -period_ns_ / 4, period_ns_ / 4);
}

void ControlLoop::run(const std::atomic<bool>& keep_running) noexcept {
  if (lockstep_) {
    while (keep_running.load(std::memory_order_relaxed)) {
      if (!mailboxes_.tick_ready.wait_for_ns(100'000'000)) continue;
      const std::int64_t start_ns = rt::monotonic_now_ns();
      step_once(start_ns);
      const double compute_us = static_cast<double>(rt::monotonic_now_ns() - start_ns) * 1e-3;
      ++stats_.cycles;
      stats_.compute_total_us += compute_us;
      stats_.compute_max_us = std::max(stats_.compute_max_us, compute_us);
      mailboxes_.stats.write(stats_);
    }
    return;
  }
  std::int64_t wake_ns = rt::monotonic_now_ns();  // the deadline this cycle was scheduled to start at
  while (keep_running.load(std::memory_order_relaxed)) {
    const std::int64_t start_ns = rt::monotonic_now_ns();
    step_once(start_ns);
    const std::int64_t end_ns = rt::monotonic_now_ns();
    const double compute_us = static_cast<double>(end_ns - start_ns) * 1e-3;
    ++stats_.cycles;
    stats_.wakeup_latency_max_us = std::max(stats_.wakeup_latency_max_us, static_cast<double>(start_ns - wake_ns) * 1e-3);
    stats_.compute_total_us += compute_us;
    stats_.compute_max_us = std::max(stats_.compute_max_us, compute_us);
    std::int64_t next_ns = wake_ns + period_ns_;
    if (sensor_.seq != phase_seq_) {  // steer only on a new sample
      phase_seq_ = sensor_.seq;
      next_ns += phase_correction_ns(wake_ns);
    }
    if (end_ns > next_ns) {  // overrun: skip the missed deadlines, never burst
      const std::int64_t missed = (end_ns - next_ns) / period_ns_ + 1;
      stats_.overruns += static_cast<std::uint64_t>(missed);
      next_ns += missed * period_ns_;
    }
    mailboxes_.stats.write(stats_);
    wake_ns = next_ns;
    rt::sleep_until_ns(next_ns);
  }
}

}  // namespace flotilla
