// VesselComms's transmit thread: each step's command and NavState, the checkpoint hand-off,
// Telemetry, and a lockstep tick's command again when the plant asks again.
#include <spdlog/spdlog.h>

#include "firmware/comms/vessel_comms_impl.hpp"
#include "flotillaPubSubTypes.h"

namespace flotilla {

// The command of the tick the plant asked for again, once more (transmit thread).
void VesselComms::answer_again(std::int64_t now_ns) {
  Impl& d = *impl_;
  const std::uint64_t tick = asked_again_tick_.exchange(kNotAsked);
  if (tick == kNotAsked) return;
  if (!d.answer.send_again(tick, now_ns)) {
    spdlog::info("tick {}: the plant asked again; not answered again (its command crossed the question, or answered no such tick)", tick);
    return;
  }
  spdlog::info("tick {}: the plant asked again; its command sent again", tick);
  d.command.seq(++d.command_seq);
  d.actuator_writer->write(&d.command);
  answered_again_.fetch_add(1, std::memory_order_relaxed);
}

// The command and the NavState of one step, and the checkpoint hand-off.
void VesselComms::publish_step(const StepReport& report, double& next_checkpoint_s) {
  Impl& d = *impl_;
  if (report.publish_command) {
    d.command.seq(++d.command_seq);
    d.command.sensor_seq(report.sensor_seq);
    d.command.sensor_plant_send_ns(report.sensor_plant_send_ns);
    d.command.stamp_s(report.stamp_s);
    d.command.tau({report.tau_n(0), report.tau_n(1), report.tau_n(2)});
    d.command.mode(static_cast<std::uint8_t>(report.mode));
    d.actuator_writer->write(&d.command);
    d.answer.on_sent(report.sensor_seq, rt::monotonic_now_ns());
    if (!d.lockstep && report.sensor_seq > d.config.warmup_cycles)
      command_sent_.record_ns(rt::monotonic_now_ns() - report.sensor_plant_send_ns);
  }
  if (!d.config.checkpoint_path.empty() && report.mode != VesselMode::kWaiting && report.stamp_s >= next_checkpoint_s) {
    next_checkpoint_s = report.stamp_s + d.config.checkpoint_period_s;
    const VesselCheckpoint checkpoint{d.config.vessel_id, report.stamp_s, report.theta_hat};
    std::string error;
    if (!d.config.checkpoint_on_transmit_thread) {
      if (d.writer != nullptr) d.writer->post_checkpoint(checkpoint);
    } else if (!write_checkpoint(d.config.checkpoint_path, checkpoint, error) && !d.checkpoint_warned) {
      spdlog::warn("checkpoint not written: {}", error);  // the measured baseline only (firmware.durable_writes)
      d.checkpoint_warned = true;
    }
  }
  // The same state again (a step without a new sample: jitter, failsafe) is not sent: the
  // neighbours would reject it as a repeat. A changed mode is; so is the waiting state (seq 0).
  const auto mode = static_cast<std::uint8_t>(report.mode);
  const bool waiting_state = report.mode == VesselMode::kWaiting && report.sensor_seq == 0;
  if (d.nav_published && report.sensor_seq == d.nav.seq() && mode == d.nav.mode() && !waiting_state) return;
  d.nav.seq(report.sensor_seq);
  d.nav.stamp_s(report.stamp_s);
  d.nav.eta({report.eta(0), report.eta(1), report.eta(2)});
  d.nav.nu({report.nu(0), report.nu(1), report.nu(2)});
  d.nav.mode(mode);
  d.nav_writer->write(&d.nav);
  d.nav_published = true;
}

// Telemetry at fleet.telemetry_rate_hz of wall time; in a running lockstep mission, of mission
// time (the run is several times faster than real time, and its record repeatable).
bool VesselComms::telemetry_due(const StepReport& report) {
  Impl& d = *impl_;
  const double rate_hz = d.config.telemetry_rate_hz;
  if (d.lockstep && report.mode != VesselMode::kWaiting) {
    if (report.stamp_s < d.next_telemetry_s) return false;
    d.next_telemetry_s = (std::floor(report.stamp_s * rate_hz + 1e-9) + 1.0) / rate_hz;
    return true;
  }
  const std::int64_t period_ns = std::llround(1e9 / rate_hz);
  const std::int64_t now_ns = rt::monotonic_now_ns();
  if (now_ns < d.next_telemetry_ns) return false;
  d.next_telemetry_ns += period_ns;
  if (d.next_telemetry_ns < now_ns) d.next_telemetry_ns = now_ns + period_ns;
  return true;
}

void VesselComms::transmit_loop(const std::atomic<bool>& keep_running) {
  Impl& d = *impl_;
  double next_checkpoint_s = 0.0;
  d.next_telemetry_ns = rt::monotonic_now_ns();
  StepReport report;
  LoopStats stats;
  while (keep_running.load()) {
    const bool fresh = take_step_report(d.mailboxes, report, 50'000'000);
    const std::int64_t cycle_start_ns = rt::monotonic_now_ns();
    if (fresh) publish_step(report, next_checkpoint_s);
    if (d.lockstep) answer_again(rt::monotonic_now_ns());
    ModeTransitionEvent event;
    while (d.transitions.pop(event)) {
      d.recent.add(event);
      spdlog::info("mode {} -> {} at t = {:.3f} s (reasons 0x{:x})", vessel_mode_name(event.from),
                   vessel_mode_name(event.to), event.stamp_s, event.reasons);
    }
    if (telemetry_due(report)) {
      d.mailboxes.stats.read(stats);
      d.telemetry.seq(++d.telemetry_seq);
      fill_telemetry(d.telemetry, report, stats, rejects_, d.recent);
      d.telemetry.nav_states_delivered(nav_delivered_.load(std::memory_order_relaxed));
      d.telemetry.mission_epoch(mission_epoch_.load(std::memory_order_relaxed));
      d.telemetry.sensor_heard(sensor_heard_.load(std::memory_order_relaxed));
      d.telemetry_writer->write(&d.telemetry);
      d.recent.count = 0;
      if (report.mode == VesselMode::kWaiting) {  // the plant drops it, and reports the link up (PlantTruth)
        d.command.seq(++d.command_seq);
        fill_waiting_command(d.command);
        d.actuator_writer->write(&d.command);
        d.answer.forget();  // not an answer to a tick
      }
    }
    if (fresh && !d.lockstep && report.sensor_seq > d.config.warmup_cycles)
      transmit_cycle_.record_ns(rt::monotonic_now_ns() - cycle_start_ns);
  }
  if (answered_again_.load() > 0)
    spdlog::info("lockstep: {} commands sent again, the plant having asked again for their ticks", answered_again_.load());
}

}  // namespace flotilla
