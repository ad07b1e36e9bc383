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
