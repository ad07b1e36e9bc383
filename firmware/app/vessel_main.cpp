// flotilla-vessel: one vessel's computer as an OS process. Four threads: the control thread
// (fixed-rate loop or lockstep ticks; mailboxes only), the comms receive and transmit threads
// (DDS), and the writer thread (tick record, checkpoints; normal priority). The main thread
// builds the vessel's slice of the scenario, sets up, waits for SIGINT/SIGTERM, shuts down.
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <memory>
#include <thread>

#include "common/config/vessel_slice.hpp"
#include "common/rt/shutdown_watchdog.hpp"
#include "firmware/app/harness_link.hpp"
#include "firmware/app/vessel_timing_report.hpp"
#include "firmware/comms/vessel_comms.hpp"
#include "firmware/storage/durable_writer.hpp"

namespace {

using namespace flotilla;

// A restarted vessel resumes with the Theta_hat of its checkpoint; a missing one starts from the
// scenario's, a corrupt one too, with a warning.
void read_checkpoint_into(const std::string& path, ExecutiveConfig& config) {
  VesselCheckpoint saved;
  std::string why;
  switch (read_checkpoint(path, config.vessel_id, saved, why)) {
    case CheckpointRead::kOk:
      config.checkpoint_valid = true;
      config.checkpoint_stamp_s = saved.stamp_s;
      config.checkpoint_theta_hat = saved.theta_hat;
      spdlog::info("resuming from checkpoint {} (Theta_hat of t = {:.2f} s, used if at most {:g} s old at the first step)",
                   path, saved.stamp_s, config.checkpoint_max_age_s);
      break;
    case CheckpointRead::kMissing: spdlog::info("no checkpoint at {}: Theta_hat from the scenario", path); break;
    case CheckpointRead::kCorrupt: spdlog::warn("checkpoint refused ({}): Theta_hat from the scenario", why); break;
  }
}

// The vessel's slice from the command line and the scenario; false (exit 2) on a bad one.
bool build_vessel_config(ProcessOptions& options, VesselConfig& config, std::unique_ptr<VesselHarness>& harness) {
  const Scenario& scenario = options.scenario;
  char* end = nullptr;
  const long id = std::strtol(options.extra["--vessel-id"].c_str(), &end, 10);
  if (end == nullptr || *end != '\0' || id < 1 || id > static_cast<long>(scenario.vessels.size())) {
    std::fprintf(stderr, "flotilla-vessel: --vessel-id must be a whole number in 1..%zu (the scenario's vessels), got '%s'\n",
                 scenario.vessels.size(), options.extra["--vessel-id"].c_str());
    return false;
  }
  config = vessel_config(scenario, static_cast<std::int32_t>(id), options.clock);
  std::string error;
  const auto fault_record = options.extra.find("--fault-record");
  harness = link_vessel_harness(scenario, config.executive.vessel_id, options.clock,
                                fault_record == options.extra.end() ? std::string() : fault_record->second, error);
  if (!error.empty()) {
    std::fprintf(stderr, "flotilla-vessel: %s\n", error.c_str());
    return false;
  }
  const auto checkpoint = options.extra.find("--checkpoint");
  if (checkpoint != options.extra.end()) config.comms.checkpoint_path = checkpoint->second;
  const auto record = options.extra.find("--record");
  if (record != options.extra.end() && scenario.firmware.record_ticks) config.record_path = record->second;
  return true;
}

void log_summary(const VesselExecutive& executive, const ControlThreadReport& report, const VesselComms& comms,
                 const DurableWriter& writer, const ExecutiveConfig& config) {
  for (const auto& warning : report.grant.warnings) spdlog::warn("{}", warning);
  spdlog::info("control thread: {} cycles, {} overruns, {} allocations and {} minor / {} major page faults after "
               "{} warm-up cycles; SCHED_FIFO {}, memory locked {}",
               report.stats.cycles, report.stats.overruns, report.allocations.allocations, report.page_faults.minor,
               report.page_faults.major, report.warmup_cycles, report.grant.fifo ? std::to_string(report.grant.fifo_priority) : "no",
               report.grant.memory_locked ? "yes" : "no");
  if (executive.checkpoint_use() == CheckpointUse::kUsed)
    spdlog::info("checkpoint used: {:.2f} s old at the first step", executive.checkpoint_age_s());
  if (executive.checkpoint_use() == CheckpointUse::kTooOld)
    spdlog::warn("checkpoint not used: {:.2f} s old at the first step (firmware.checkpoint_max_age_s {:g}); "
                 "Theta_hat from the scenario", executive.checkpoint_age_s(), config.checkpoint_max_age_s);
  spdlog::info("law: {} steps saturated to the actuator limits, {} re-entries", executive.saturated_steps(),
               executive.controller().reentries());
  const DurableWriterStats& w = writer.stats();
  spdlog::info("writer thread: {} ticks recorded, {} lost, {} checkpoints written{}{}", w.ticks_recorded, w.ticks_lost,
               w.checkpoints_written, w.first_error.empty() ? "" : "; ", w.first_error);
  const auto& r = comms.rejects();
  spdlog::info("stopped; samples accepted {}, rejected: non-finite {}, bad id {}, bad stamp {}, impossible {}, out of order {}, "
               "repeated {}, outside the clock window {}, mission refused {}",
               r.accepted.load(), r.non_finite.load(), r.bad_id.load(), r.bad_stamp.load(), r.impossible.load(),
               r.out_of_order.load(), r.repeated.load(), r.outside_window.load(), r.mission_refused.load());
}

// Signals go to the main thread only (sigwait); every other thread blocks them.
sigset_t block_stop_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

// The four threads until SIGINT or SIGTERM, then an orderly stop (the writer drains last).
void run_until_signalled(const sigset_t& signals, VesselComms& comms, ControlLoop& loop, VesselMailboxes& mailboxes,
                         DurableWriter& writer, bool memory_locked) {
  std::atomic<bool> keep_running{true};
  std::thread receive([&] { comms.receive_loop(keep_running); });
  pthread_setname_np(receive.native_handle(), "receive");  // named for ps, gdb and processes.json
  std::thread transmit([&] { comms.transmit_loop(keep_running); });
  pthread_setname_np(transmit.native_handle(), "transmit");
  // Created after the participant, so that Fast DDS's threads keep the comms priority.
  std::thread control([&] { loop.run(keep_running, memory_locked); });
  pthread_setname_np(control.native_handle(), "control");
  int received = 0;
  sigwait(&signals, &received);
  spdlog::info("signal {}: stopping", received);
  keep_running = false;
  comms.wake();
  mailboxes.tick_ready.post();
  mailboxes.report_ready.post();
  control.join();
  receive.join();
  transmit.join();
  writer.stop();
}

// The participant's deletion, bounded (common/rt/shutdown_watchdog.hpp): every output is written by now.
void stop_comms_bounded(VesselComms& comms) {
  const rt::ShutdownWatchdog bounded(3.0, "the DDS participant's deletion");
  comms.stop();
}

}  // namespace

int main(int argc, char** argv) {
  auto options = parse_process_options(argc, argv, "flotilla-vessel", {"--vessel-id", "--timing-out", "--checkpoint", "--record", "--fault-record"},
                                       {"--vessel-id"});
  VesselConfig config;
  std::unique_ptr<VesselHarness> harness;
  if (!options || !build_vessel_config(*options, config, harness)) return 2;
  const std::int32_t vessel_id = config.executive.vessel_id;
  spdlog::set_pattern("[%H:%M:%S.%e] [vessel " + std::to_string(vessel_id) + "] [%l] %v");
  const std::string timing_out = options->extra.count("--timing-out") ? options->extra["--timing-out"] : "";
  const std::string durable_writes = options->scenario.firmware.durable_writes;
  options.reset();  // the scenario is not needed any more: the vessel runs on its slice

  const sigset_t signals = block_stop_signals();
  rt::RealtimeGrant memory_grant;
  rt::lock_process_memory(config.loop.realtime, memory_grant);
  for (const auto& warning : memory_grant.warnings) spdlog::warn("{}", warning);
  if (memory_grant.thread_stack_bytes > 0)
    spdlog::info("threads created from now on: {} KiB of stack each", memory_grant.thread_stack_bytes / 1024);
  if (!config.comms.checkpoint_path.empty()) read_checkpoint_into(config.comms.checkpoint_path, config.executive);
  auto mailboxes = std::make_unique<VesselMailboxes>();
  auto executive = std::make_unique<VesselExecutive>(config.executive);
  std::string error;
  // The writer thread first: it sets itself to normal scheduling whatever it inherits.
  DurableWriter writer(mailboxes->record, config.record_path,
                       config.comms.checkpoint_on_transmit_thread ? "" : config.comms.checkpoint_path);
  if (!writer.start(config.executive, error)) {
    spdlog::error("{}", error);
    return 1;
  }
  // Real time: the comms side (Fast DDS's threads, created with the participant, and the receive
  // and transmit threads) runs at SCHED_FIFO below the control thread: every thread inherits the
  // scheduling of the thread that creates it, so this thread takes the comms priority first.
  rt::RealtimeGrant comms_grant;
  rt::apply_thread_realtime(config.loop.comms_realtime, comms_grant);
  for (const auto& warning : comms_grant.warnings) spdlog::warn("comms threads: {}", warning);
  VesselComms comms(config.comms, harness.get(), *mailboxes, executive->transitions(), &writer);
  if (!comms.start(error)) {
    spdlog::error("{}", error);
    return 1;
  }
  const VesselLoopConfig& l = config.loop;
  auto loop = std::make_unique<ControlLoop>(*executive, *mailboxes, l.period_ns, l.lockstep, l.phase_lock, l.phase_lead_ns,
                                            l.max_sample_wait_ns, l.realtime, l.warmup_cycles);
  loop->record_ticks(!config.record_path.empty());

  spdlog::info("up: {} clock, {:g} Hz control, transport {}, domain {}, simulation harness {}{}",
               l.lockstep ? "lockstep" : "realtime", 1e9 / static_cast<double>(l.period_ns), config.comms.transport,
               config.comms.domain_id, vessel_has_harness() ? "built in" : "absent", harness ? "" : " (unused)");

  run_until_signalled(signals, comms, *loop, *mailboxes, writer, memory_grant.memory_locked);
  const ControlThreadReport& report = loop->report();
  log_summary(*executive, report, comms, writer, config.executive);
  const VesselCommsTiming comms_timing{&comms.command_sent_latency(), &comms.transmit_cycle(), durable_writes};
  if (!timing_out.empty() && !write_timing_report(timing_out, vessel_id, report, comms_timing, config.executive.control_period_s,
                                                  rt::process_rss_kib(), rt::process_thread_count())) {
    spdlog::error("cannot write {}", timing_out);
  }
  stop_comms_bounded(comms);
  return 0;
}
