#include "firmware/executive/control_loop.hpp"

#include <algorithm>

namespace flotilla {

void ControlLoop::await_sample() noexcept {
  mailboxes_.sensor.read(sensor_);
  if (max_sample_wait_ns_ <= 0 || !sensor_.valid || !sensor_.mission_running || sensor_.plant_send_ns <= 0) return;
  // The plant sends one sample per period. If the newest one here was sent more than half a
  // period ago, its successor is due or already sent and still in flight: wait for it (bounded).
  // Without this, a loop waking just after the plant's send but before the sample's delivery
  // would use the previous sample, and its phase lock would settle one whole period late.
  // Once a wait has timed out, the stream has stopped (a frozen plant, a lost link): run on what
  // is here without waiting again until a new sample arrives.
  const std::int64_t start_ns = rt::monotonic_now_ns();
  if (start_ns - sensor_.plant_send_ns <= period_ns_ / 2 || sensor_.seq == gave_up_on_seq_) return;
  const std::uint64_t have = sensor_.seq;
  const std::int64_t give_up_ns = start_ns + max_sample_wait_ns_;
  while (sensor_.seq == have) {
    const std::int64_t left_ns = give_up_ns - rt::monotonic_now_ns();
    if (left_ns <= 0) {
      ++report_.sample_wait_timeouts;
      gave_up_on_seq_ = have;
      return;
    }
    mailboxes_.sensor_ready.wait_for_ns(left_ns);
    mailboxes_.sensor.read(sensor_);
  }
  report_.sample_wait.record_ns(rt::monotonic_now_ns() - start_ns);
}

void ControlLoop::step_once(std::int64_t now_ns) noexcept {
  if (lockstep_) mailboxes_.sensor.read(sensor_);
  mailboxes_.neighbours.read(neighbours_);
  const bool new_mission = mailboxes_.mission.read(mission_);
  // Lockstep's clock is the tick's mission time: the neighbours' samples are aged in it (comms).
  if (lockstep_) now_ns = ticks_to_ns(std::max(sensor_.tick, sensor_.seq), period_ns_);
  const StepReport report = executive_.step(sensor_, neighbours_, mission_, now_ns);
  mailboxes_.report.write(report);
  mailboxes_.report_ready.post();
  if (record_ticks_) record_step(report, now_ns, new_mission);
}

// A new mission first (a full mission ring: its steps become a gap in the record), then the step.
void ControlLoop::record_step(const StepReport& report, std::int64_t now_ns, bool new_mission) noexcept {
  if (new_mission) {
    ++mission_version_;
    MissionChange* change = mailboxes_.record.missions.claim();
    if (change != nullptr) {
      change->version = mission_version_;
      change->mission = mission_;
      mailboxes_.record.missions.publish();
    }
  }
  RecordedStep* step = mailboxes_.record.steps.claim();  // full: dropped, and the record shows a gap
  if (step == nullptr) return;
  step->tick_index = report.step;
  step->now_ns = now_ns;
  step->sensor = sensor_;
  step->neighbours = neighbours_;
  step->outputs = record::tick_outputs(report);
  step->mission_version = mission_version_;
  mailboxes_.record.steps.publish();
}

std::int64_t ControlLoop::phase_correction_ns(std::int64_t wake_ns) const noexcept {
  if (!phase_lock_ || !sensor_.valid || sensor_.plant_send_ns <= 0) return 0;
  // Where this cycle started relative to the sample's send time plus the lead, wrapped to half a period.
  std::int64_t error_ns = (wake_ns - sensor_.plant_send_ns - phase_lead_ns_) % period_ns_;
  if (error_ns > period_ns_ / 2) error_ns -= period_ns_;
  if (error_ns < -period_ns_ / 2) error_ns += period_ns_;
  // Steer half the error per cycle, at most a quarter period: converges in a few cycles, and a
  // late or jittered sample moves the phase only a little.
  return std::clamp(-error_ns / 2, -period_ns_ / 4, period_ns_ / 4);
}

void ControlLoop::end_of_cycle(std::uint64_t cycle) noexcept {
  if (cycle == report_.warmup_cycles) {
    report_.wakeup_latency.reset();
    report_.compute_time.reset();
    report_.period.reset();
    report_.sample_wait.reset();
    report_.sensor_delivery.reset();
    report_.sample_wait_timeouts = 0;
    report_.compute_window_count = 0;
    window_sum_us_ = window_max_us_ = 0.0;
    window_cycles_ = 0;
    faults_at_warmup_ = rt::thread_page_faults();
    rt::reset_thread_allocation_counts();
    rt::arm_allocation_counting();
  }
  if (cycle > report_.warmup_cycles) ++report_.measured_cycles;  // the reset cycle's own data is gone
  mailboxes_.stats.write(stats_);
}

void ControlLoop::record_compute(std::int64_t compute_ns) noexcept {
  const double us = static_cast<double>(compute_ns) * 1e-3;
  report_.compute_time.record_ns(compute_ns);
  stats_.compute_total_us += us;
  stats_.compute_max_us = std::max(stats_.compute_max_us, us);
  window_sum_us_ += us;
  window_max_us_ = std::max(window_max_us_, us);
  if (++window_cycles_ < report_.cycles_per_window) return;
  if (report_.compute_window_count < report_.compute_windows.size()) {
    report_.compute_windows[report_.compute_window_count++] =
        ComputeWindow{static_cast<float>(window_sum_us_ / static_cast<double>(window_cycles_)), static_cast<float>(window_max_us_)};
  }
  window_sum_us_ = window_max_us_ = 0.0;
  window_cycles_ = 0;
}

void ControlLoop::run(const std::atomic<bool>& keep_running, bool memory_locked) noexcept {
  rt::apply_thread_realtime(realtime_, report_.grant);
  report_.grant.memory_locked = memory_locked;
  const rt::RealtimeGrant& g = report_.grant;
  stats_.granted = static_cast<std::uint8_t>((g.memory_locked ? kGrantMemoryLocked : 0) | (g.fifo ? kGrantFifo : 0) |
                                             (g.pinned ? kGrantPinned : 0) | (g.stack_prefaulted ? kGrantStackPrefaulted : 0));
  stats_.fifo_priority = static_cast<std::int16_t>(g.fifo ? g.fifo_priority : 0);
  stats_.cpu = static_cast<std::int16_t>(g.pinned ? g.cpu : -1);
  if (report_.warmup_cycles == 0) end_of_cycle(0);
  if (lockstep_) run_lockstep(keep_running);
  else run_realtime(keep_running);
  rt::disarm_allocation_counting();
  report_.allocations = rt::thread_allocation_counts();
  const rt::PageFaults now = rt::thread_page_faults();
  report_.page_faults = rt::PageFaults{now.minor - faults_at_warmup_.minor, now.major - faults_at_warmup_.major};
  if (report_.measured_cycles == 0) report_.allocations = rt::AllocationCounts{};
  report_.stats = stats_;
}

void ControlLoop::run_lockstep(const std::atomic<bool>& keep_running) noexcept {
  while (keep_running.load(std::memory_order_relaxed)) {
    if (!mailboxes_.tick_ready.wait_for_ns(100'000'000) || !keep_running.load(std::memory_order_relaxed)) continue;
    const std::int64_t start_ns = rt::monotonic_now_ns();
    step_once(start_ns);
    record_compute(rt::monotonic_now_ns() - start_ns);
    ++stats_.cycles;
    end_of_cycle(stats_.cycles);
  }
}

void ControlLoop::run_realtime(const std::atomic<bool>& keep_running) noexcept {
  std::int64_t wake_ns = rt::monotonic_now_ns();  // the deadline this cycle was scheduled to start at
  std::int64_t previous_start_ns = 0;
  while (keep_running.load(std::memory_order_relaxed)) {
    const std::int64_t woke_ns = rt::monotonic_now_ns();
    await_sample();
    const std::int64_t start_ns = rt::monotonic_now_ns();
    step_once(start_ns);
    const std::int64_t end_ns = rt::monotonic_now_ns();
    const std::int64_t compute_ns = end_ns - start_ns;
    report_.wakeup_latency.record_ns(woke_ns - wake_ns);
    if (woke_ns - wake_ns > report_.late_wakeup_threshold_ns) {
      report_.events.record_late_wakeup(woke_ns, woke_ns - wake_ns);
    }
    record_compute(compute_ns);
    if (previous_start_ns != 0) report_.period.record_ns(woke_ns - previous_start_ns);
    previous_start_ns = woke_ns;
    ++stats_.cycles;
    stats_.wakeup_latency_max_us = std::max(stats_.wakeup_latency_max_us, static_cast<double>(woke_ns - wake_ns) * 1e-3);
    std::int64_t next_ns = wake_ns + period_ns_;
    if (sensor_.seq != phase_seq_) {  // steer only on a new sample
      phase_seq_ = sensor_.seq;
      if (sensor_.plant_send_ns > 0) report_.sensor_delivery.record_ns(sensor_.received_ns - sensor_.plant_send_ns);
      next_ns += phase_correction_ns(wake_ns);
    }
    if (end_ns > next_ns) {  // overrun: skip the missed deadlines, never burst
      const std::int64_t missed = (end_ns - next_ns) / period_ns_ + 1;
      stats_.overruns += static_cast<std::uint64_t>(missed);
      report_.events.record_overrun(end_ns, end_ns - next_ns, static_cast<std::uint32_t>(missed));
      next_ns += missed * period_ns_;
    }
    end_of_cycle(stats_.cycles);
    wake_ns = next_ns;
    rt::sleep_until_ns(next_ns);
  }
}

}  // namespace flotilla
