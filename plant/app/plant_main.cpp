// flotilla-plant: the water of the whole fleet as one DDS process. Integrates every vessel's
// dynamics at plant.step_hz (RK4, zero-order hold of each vessel's last command), publishes each
// vessel's SensorState at the control rate and the ground truth for recording, and zeroes a
// silent vessel's thrust (actuator watchdog). Clocks: realtime (the wall clock paces the steps)
// or lockstep (a tick advances when every vessel's command for it has arrived). plant/README.md.
#include <spdlog/spdlog.h>

#include <csignal>
#include <string>

#include "common/config/plant_slice.hpp"
#include "common/config/process_options.hpp"
#include "common/rt/realtime_setup.hpp"
#include "common/rt/shutdown_watchdog.hpp"
#include "plant/app/plant_loop.hpp"
#include "plant/comms/plant_comms.hpp"
#include "plant/simulation/fleet_plant.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// The loop runs on this thread: raised once the participant exists (Fast DDS's threads stay at
// the comms priority they were created with). `grant`: the memory locking's, done before.
void raise_loop_thread(const flotilla::rt::RealtimeRequest& request, flotilla::rt::RealtimeGrant grant) {
  flotilla::rt::apply_thread_realtime(request, grant);
  for (const auto& warning : grant.warnings) spdlog::warn("{}", warning);
  spdlog::info("loop thread: SCHED_FIFO {}, memory locked {}", grant.fifo ? std::to_string(grant.fifo_priority) : "no",
               grant.memory_locked ? "yes" : "no");
}

std::string option(const flotilla::ProcessOptions& options, const std::string& name) {
  const auto found = options.extra.find(name);
  return found == options.extra.end() ? std::string() : found->second;
}

}  // namespace

int main(int argc, char** argv) {
  auto options = flotilla::parse_process_options(argc, argv, "flotilla-plant", {"--timing-out", "--checkpoint", "--fault-record"}, {});
  if (!options) return 2;
  spdlog::set_pattern("[%H:%M:%S.%e] [plant] [%l] %v");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const flotilla::PlantConfig config = flotilla::plant_config(options->scenario, options->clock);
  const std::string checkpoint = config.lockstep ? std::string() : option(*options, "--checkpoint");
  const std::string timing_out = option(*options, "--timing-out");

  // Memory locked before any thread exists, so that every thread (Fast DDS's too) gets the
  // default stack lock_process_memory sets instead of 8 MiB of locked stack each.
  flotilla::rt::RealtimeGrant memory_grant;
  flotilla::rt::lock_process_memory(config.realtime.loop, memory_grant);
  // Fast DDS's threads, created with the participant, inherit this thread's scheduling.
  flotilla::rt::RealtimeGrant comms_grant;
  flotilla::rt::apply_thread_realtime(config.realtime.comms, comms_grant);
  for (const auto& warning : comms_grant.warnings) spdlog::warn("DDS threads: {}", warning);

  flotilla::FleetPlant water(config);
  if (!checkpoint.empty()) flotilla::plant::resume_from_checkpoint(water, checkpoint);
  std::string error;
  std::unique_ptr<flotilla::plant::PlantComms> comms = flotilla::plant::PlantComms::create(config, error);
  if (!comms) {
    spdlog::error("{}", error);
    return 1;
  }
  flotilla::plant::PlantLoop loop(config, water, *comms, g_stop);
  loop.write_checkpoints_to(checkpoint);
  if (const std::string record = option(*options, "--fault-record"); !record.empty()) loop.record_faults_to(record);
  raise_loop_thread(config.realtime.loop, memory_grant);

  // Read commands, step the water, write sensors and truth, on the scenario's clock.
  if (loop.wait_for_mission()) {
    if (config.lockstep) loop.run_lockstep();
    else loop.run_realtime();
    loop.idle_until_stopped();
  }
  spdlog::info("stopping; {} invalid commands rejected", comms->rejected());
  loop.intake().log_rejections();
  if (!timing_out.empty() && !loop.intake().write_latency_report(timing_out, config.lockstep, flotilla::rt::process_rss_kib()))
    spdlog::error("cannot write {}", timing_out);
  {
    const flotilla::rt::ShutdownWatchdog bounded(3.0, "the DDS participant's deletion");
    comms->shutdown();
  }
  return 0;
}
