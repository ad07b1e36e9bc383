// flotilla-vessel: one vessel's computer as an OS process. Three threads: the control thread
// (fixed-rate loop or lockstep ticks; mailboxes only), and the comms receive and transmit
// threads (DDS). The main thread sets up, waits for SIGINT/SIGTERM, and shuts down cleanly.
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <memory>
#include <thread>

#include <fstream>

#include "common/config/process_options.hpp"
#include "common/results/json_text.hpp"
#include "common/results/timing_json.hpp"
#include "firmware/comms/checkpoint.hpp"
#include "firmware/comms/vessel_comms.hpp"
#include "firmware/executive/control_loop.hpp"

namespace {

// The control thread's measurements as JSON (tools/flotilla timing reads these).
bool write_timing_report(const std::string& path, std::int32_t vessel_id, const flotilla::ControlThreadReport& r,
                         const flotilla::rt::LatencyHistogram& command_sent, double period_s, long rss_kib,
                         int threads) {
  using flotilla::json_number;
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
  for (std::size_t k = 0; k < r.grant.warnings.size(); ++k) file << (k ? ", " : "") << flotilla::json_string(r.grant.warnings[k]);
  file << "]},\n \"wakeup_latency_us\": " << flotilla::histogram_json(r.wakeup_latency)
       << ",\n \"compute_us\": " << flotilla::histogram_json(r.compute_time)
       << ",\n \"period_us\": " << flotilla::histogram_json(r.period)
       << ",\n \"sample_wait_us\": " << flotilla::histogram_json(r.sample_wait)
       << ",\n \"sensor_delivery_us\": " << flotilla::histogram_json(r.sensor_delivery)
       << ",\n \"command_sent_us\": " << flotilla::histogram_json(command_sent)
       << ", \"sample_wait_timeouts\": " << r.sample_wait_timeouts
       << ",\n \"compute_window_s\": " << json_number(static_cast<double>(r.cycles_per_window) * period_s)
       << ", \"compute_windows_us\": [";
  for (std::size_t k = 0; k < r.compute_window_count; ++k) {
    file << (k ? ", " : "") << "[" << json_number(r.compute_windows[k].mean_us) << ", "
         << json_number(r.compute_windows[k].max_us) << "]";
  }
  file << "]}\n";
  return static_cast<bool>(file);
}

}  // namespace

int main(int argc, char** argv) {
  auto options = flotilla::parse_process_options(argc, argv, "flotilla-vessel",
                                                 {"--vessel-id", "--timing-out", "--checkpoint"}, {"--vessel-id"});
  if (!options) return 2;
  const flotilla::Scenario& scenario = options->scenario;
  char* end = nullptr;
  const long id = std::strtol(options->extra["--vessel-id"].c_str(), &end, 10);
  if (end == nullptr || *end != '\0' || id < 1 || id > static_cast<long>(scenario.vessels.size())) {
    std::fprintf(stderr, "flotilla-vessel: --vessel-id must be a whole number in 1..%zu (the scenario's vessels), got '%s'\n",
                 scenario.vessels.size(), options->extra["--vessel-id"].c_str());
    return 2;
  }
  const std::int32_t vessel_id = static_cast<std::int32_t>(id);
  spdlog::set_pattern("[%H:%M:%S.%e] [vessel " + std::to_string(vessel_id) + "] [%l] %v");

  // Signals go to the main thread only (sigwait); every other thread blocks them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const bool lockstep = options->clock == flotilla::ClockMode::kLockstep;
  const flotilla::RealtimeSpec& rt_spec = scenario.firmware.realtime;
  flotilla::rt::RealtimeRequest realtime;
  realtime.lock_memory = rt_spec.lock_memory;
  realtime.fifo_priority = rt_spec.fifo_priority;
  realtime.cpu = rt_spec.cpu;
  realtime.prefault_stack_bytes = static_cast<std::size_t>(rt_spec.prefault_stack_kib * 1024.0);
  flotilla::rt::RealtimeGrant memory_grant;
  flotilla::rt::lock_process_memory(realtime, memory_grant);
  for (const auto& warning : memory_grant.warnings) spdlog::warn("{}", warning);
  flotilla::ExecutiveConfig config;
  config.vessel_id = vessel_id;
  config.controller = scenario.firmware.controller;
  config.theta_hat_initial = scenario.theta_hat_initial;
  config.control_period_s = flotilla::control_period_s(scenario);
  config.sensor_timeout_ns = std::llround(scenario.fleet.sensor_timeout_ms * 1e6);
  config.nav_timeout_ns = std::llround(scenario.fleet.nav_timeout_ms * 1e6);
  config.neighbour_predict_ns = std::llround(scenario.fleet.neighbour_predict_ms * 1e6);
  config.neighbour_forget_ns = std::llround(scenario.fleet.neighbour_forget_s * 1e9);
  config.controller.obstacle_radius_m = scenario.fleet.obstacle_radius_m;
  config.hold_last_command = scenario.fleet.sensor_stale_action == "hold_last_command";
  config.hold_last_command_ns = std::llround(scenario.fleet.hold_last_command_ms * 1e6);
  config.sensor_recovery_ns = std::llround(scenario.fleet.sensor_recovery_ms * 1e6);
  config.nav_recovery_ns = std::llround(scenario.fleet.nav_recovery_ms * 1e6);
  config.checkpoint_max_age_s = scenario.firmware.checkpoint_max_age_s;

  // A restarted vessel resumes with the Theta_hat of its checkpoint; a missing one starts from
  // the scenario's, a corrupt one too, with a warning.
  const auto checkpoint = options->extra.find("--checkpoint");
  if (checkpoint != options->extra.end()) {
    flotilla::VesselCheckpoint saved;
    std::string why;
    switch (flotilla::read_checkpoint(checkpoint->second, vessel_id, saved, why)) {
      case flotilla::CheckpointRead::kOk:
        config.checkpoint_valid = true;
        config.checkpoint_stamp_s = saved.stamp_s;
        config.checkpoint_theta_hat = saved.theta_hat;
        spdlog::info("resuming from checkpoint {} (Theta_hat of t = {:.2f} s, used if at most {:g} s old at the first step)",
                     checkpoint->second, saved.stamp_s, config.checkpoint_max_age_s);
        break;
      case flotilla::CheckpointRead::kMissing:
        spdlog::info("no checkpoint at {}: Theta_hat from the scenario", checkpoint->second);
        break;
      case flotilla::CheckpointRead::kCorrupt:
        spdlog::warn("checkpoint refused ({}): Theta_hat from the scenario", why);
        break;
    }
  }
  auto mailboxes = std::make_unique<flotilla::VesselMailboxes>();
  auto executive = std::make_unique<flotilla::VesselExecutive>(config);
  // Real time: the comms side (Fast DDS's threads, created with the participant, and the receive
  // and transmit threads) runs at SCHED_FIFO below the control thread: every thread inherits the
  // scheduling of the thread that creates it, so this thread takes the comms priority first.
  // Lockstep runs flat out: there, real-time comms would only starve the shore side.
  flotilla::rt::RealtimeGrant comms_grant;
  flotilla::rt::apply_thread_realtime(
      flotilla::rt::RealtimeRequest{false, lockstep ? 0 : rt_spec.comms_fifo_priority, lockstep ? -1 : rt_spec.comms_cpu, 0},
      comms_grant);
  for (const auto& warning : comms_grant.warnings) spdlog::warn("comms threads: {}", warning);
  flotilla::VesselComms comms(*options, vessel_id, *mailboxes, executive->transitions());
  if (checkpoint != options->extra.end()) comms.set_checkpoint(checkpoint->second, 1.0);
  std::string error;
  if (!comms.start(error)) {
    spdlog::error("{}", error);
    return 1;
  }
  const std::int64_t period_ns = std::llround(config.control_period_s * 1e9);
  auto loop = std::make_unique<flotilla::ControlLoop>(
      *executive, *mailboxes, period_ns, lockstep, scenario.fleet.phase_lock,
      std::llround((scenario.fleet.phase_lock_lead_ms + static_cast<double>(vessel_id - 1) * scenario.fleet.phase_lock_stagger_ms) * 1e6),
      std::llround(scenario.fleet.max_sample_wait_ms * 1e6), realtime,
      static_cast<std::uint64_t>(rt_spec.warmup_cycles));

  std::atomic<bool> keep_running{true};
  std::thread receive([&] { comms.receive_loop(keep_running); });
  std::thread transmit([&] { comms.transmit_loop(keep_running); });
  // Created after the participant, so that Fast DDS's threads keep the comms priority.
  std::thread control([&] { loop->run(keep_running, memory_grant.memory_locked); });
  spdlog::info("up: {} clock, {} Hz control, transport {}, domain {}", lockstep ? "lockstep" : "realtime",
               scenario.firmware.control_rate_hz, scenario.fleet.transport, scenario.fleet.domain_id);

  int received = 0;
  sigwait(&signals, &received);
  spdlog::info("signal {}: stopping", received);
  keep_running = false;
  comms.wake();
  mailboxes->tick_ready.post();
  mailboxes->report_ready.post();
  control.join();
  receive.join();
  transmit.join();
  const flotilla::ControlThreadReport& report = loop->report();
  for (const auto& warning : report.grant.warnings) spdlog::warn("{}", warning);
  spdlog::info("control thread: {} cycles, {} overruns, {} allocations and {} minor / {} major page faults after "
               "{} warm-up cycles; SCHED_FIFO {}, memory locked {}",
               report.stats.cycles, report.stats.overruns, report.allocations.allocations, report.page_faults.minor,
               report.page_faults.major, report.warmup_cycles, report.grant.fifo ? std::to_string(report.grant.fifo_priority) : "no",
               report.grant.memory_locked ? "yes" : "no");
  const auto timing_out = options->extra.find("--timing-out");
  if (timing_out != options->extra.end() &&
      !write_timing_report(timing_out->second, vessel_id, report, comms.command_sent_latency(), config.control_period_s,
                           flotilla::rt::process_rss_kib(),
                           flotilla::rt::process_thread_count())) {
    spdlog::error("cannot write {}", timing_out->second);
  }
  switch (executive->checkpoint_use()) {
    case flotilla::CheckpointUse::kUsed:
      spdlog::info("checkpoint used: {:.2f} s old at the first step", executive->checkpoint_age_s());
      break;
    case flotilla::CheckpointUse::kTooOld:
      spdlog::warn("checkpoint not used: {:.2f} s old at the first step (firmware.checkpoint_max_age_s {:g}); "
                   "Theta_hat from the scenario", executive->checkpoint_age_s(), config.checkpoint_max_age_s);
      break;
    default: break;
  }
  spdlog::info("law: {} steps saturated to the actuator limits, {} re-entries",
               executive->saturated_steps(), executive->controller().reentries());
  const auto& r = comms.rejects();
  spdlog::info("stopped; samples accepted {}, rejected: non-finite {}, bad id {}, bad stamp {}, impossible {}, "
               "out of order {}; lockstep timeouts {}",
               r.accepted.load(), r.non_finite.load(), r.bad_id.load(), r.bad_stamp.load(), r.impossible.load(),
               r.out_of_order.load(), comms.lockstep_timeouts());
  comms.stop();
  return 0;
}
