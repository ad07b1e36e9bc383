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

#include "common/config/process_options.hpp"
#include "firmware/comms/vessel_comms.hpp"
#include "firmware/executive/control_loop.hpp"

int main(int argc, char** argv) {
  auto options = flotilla::parse_process_options(argc, argv, "flotilla-vessel", {"--vessel-id"}, {"--vessel-id"});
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
  flotilla::ExecutiveConfig config;
  config.vessel_id = vessel_id;
  config.controller = scenario.firmware.controller;
  config.theta_hat_initial = scenario.theta_hat_initial;
  config.control_period_s = flotilla::control_period_s(scenario);
  config.lockstep = lockstep;
  config.sensor_timeout_ns = std::llround(scenario.fleet.sensor_timeout_ms * 1e6);
  config.nav_timeout_ns = std::llround(scenario.fleet.nav_timeout_ms * 1e6);

  auto mailboxes = std::make_unique<flotilla::VesselMailboxes>();
  auto executive = std::make_unique<flotilla::VesselExecutive>(config);
  flotilla::VesselComms comms(*options, vessel_id, *mailboxes, executive->transitions());
  std::string error;
  if (!comms.start(error)) {
    spdlog::error("{}", error);
    return 1;
  }
  const std::int64_t period_ns = std::llround(config.control_period_s * 1e9);
  flotilla::ControlLoop loop(*executive, *mailboxes, period_ns, lockstep,
                            std::llround(scenario.fleet.phase_lock_lead_ms * 1e6));

  std::atomic<bool> keep_running{true};
  std::thread receive([&] { comms.receive_loop(keep_running); });
  std::thread transmit([&] { comms.transmit_loop(keep_running); });
  std::thread control([&] { loop.run(keep_running); });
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
  const auto& r = comms.rejects();
  spdlog::info("stopped; samples accepted {}, rejected: non-finite {}, bad id {}, bad stamp {}, impossible {}, "
               "out of order {}; lockstep timeouts {}",
               r.accepted.load(), r.non_finite.load(), r.bad_id.load(), r.bad_stamp.load(), r.impossible.load(),
               r.out_of_order.load(), comms.lockstep_timeouts());
  comms.stop();
  return 0;
}
