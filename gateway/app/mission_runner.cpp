#include "gateway/app/mission_runner.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "gateway/comms/formation_command.hpp"

namespace flotilla::gateway {

namespace {

constexpr double kWaitSliceS = 0.1;          // longest sleep of the loop between checks
constexpr auto kStatusPeriod = std::chrono::milliseconds(1000);  // status and waiting lines, wall time
constexpr double kRealtimeGraceS = 10.0;     // real time: give up duration + this after the start
constexpr double kLockstepStallMinS = 30.0;  // lockstep: give up when no tick completes this long
constexpr double kStopLingerS = 0.3;         // keep the stopped command served before leaving

const char* clock_name(bool lockstep) { return lockstep ? "lockstep" : "realtime"; }

}  // namespace

const char* end_reason_name(EndReason reason) {
  switch (reason) {
    case EndReason::kCompleted:
      return "completed";
    case EndReason::kInterrupted:
      return "interrupted";
    case EndReason::kStartupTimeout:
      return "startup timeout";
    case EndReason::kMissionTimeout:
      return "mission timeout";
    case EndReason::kStalled:
      return "stalled";
    case EndReason::kOutputError:
      return "output error";
  }
  return "?";
}

MissionRunner::MissionRunner(const GatewayConfig& config, const RunSettings& settings,
                             const std::atomic<bool>& stop_requested, Clock::time_point gateway_start)
    : config_(config),
      settings_(settings),
      stop_requested_(stop_requested),
      gateway_start_(gateway_start),
      vessel_count_(config.vessel_count),
      recorder_(config),
      telemetry_(vessel_count_),
      startup_(vessel_count_, config.expected_neighbours),
      nav_(static_cast<std::size_t>(config.vessel_count)) {}

double MissionRunner::seconds_since(Clock::time_point t0) const {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void MissionRunner::publish(std::uint8_t mission_state) {
  ++epoch_;
  if (!comms_->publish(make_formation_command(config_, epoch_, mission_state))) {
    spdlog::error("cannot publish the formation command (epoch {})", epoch_);
  }
}

void MissionRunner::republish_running() {
  if (!comms_->publish(make_formation_command(config_, epoch_, msg::kMissionRunning))) {
    spdlog::error("cannot publish the formation command (epoch {})", epoch_);
  }
}

int MissionRunner::run(GatewayComms& comms) {
  comms_ = &comms;
  comms.set_recorder(mcap_.get());
  EndReason reason = EndReason::kCompleted;
  if (rejoined_) {
    // The fleet kept its mission while the gateway was gone: serve the same command again.
    republish_running();
    enter(MissionPhase::kRunning);
    start_chart_plotters();
    spdlog::info("mission rejoined (epoch {}, {} clock, domain {}, transport {}), {:.2f} s after its start", epoch_,
                 clock_name(config_.lockstep), config_.fleet.domain_id, settings_.transport_name,
                 seconds_since(*mission_start_));
  } else {
    reason = wait_for_fleet();
    if (reason == EndReason::kCompleted) start_mission();
  }
  if (reason == EndReason::kCompleted) {
    reason = record_mission();
    mission_end_ = Clock::now();
    print_status();
  }
  stop_mission(reason);
  const bool recorded = close_recording();
  close_live_outputs();
  bool checks_pass = false;
  if (!write_outputs(reason, checks_pass) || !recorded) return 1;
  return reason == EndReason::kCompleted && checks_pass ? 0 : 1;
}

// 1. The mission, waiting: vessels that join now (or later: transient local) learn it.
// 2. Wait for the fleet, until it is up (kCompleted), a signal or the start-up timeout.
EndReason MissionRunner::wait_for_fleet() {
  publish(msg::kMissionWaiting);
  enter(MissionPhase::kWaiting);
  spdlog::info("mission published: {} vessels, {:.1f} s, control {:g} Hz, {} clock, domain {}, transport {}",
               vessel_count_, config_.duration_s, config_.control_rate_hz, clock_name(config_.lockstep),
               config_.fleet.domain_id, settings_.transport_name);
  Clock::time_point next_line = Clock::now();
  while (true) {
    if (stop_requested_.load()) return EndReason::kInterrupted;
    comms_->wait(kWaitSliceS);
    drain();
    if (startup_.fleet_up()) return EndReason::kCompleted;
    if (Clock::now() >= next_line) {
      print_waiting();
      next_line = Clock::now() + kStatusPeriod;
    }
    if (seconds_since(gateway_start_) > config_.fleet.startup_timeout_s) {
      spdlog::error("fleet not up within fleet.startup_timeout_s = {:g} s: {}", config_.fleet.startup_timeout_s,
                    startup_.missing());
      return EndReason::kStartupTimeout;
    }
  }
}

void MissionRunner::start_mission() {
  print_waiting();
  publish(msg::kMissionRunning);
  mission_start_ = Clock::now();
  journal_start();
  enter(MissionPhase::kRunning);
  spdlog::info("mission started, {:.2f} s after gateway start", seconds_since(gateway_start_));
  start_chart_plotters();
}

// 3. Record until the final tick is complete (or a signal, the real-time limit, a lockstep stall).
EndReason MissionRunner::record_mission() {
  const double stall_limit_s = std::max(kLockstepStallMinS, 4.0e-3 * config_.fleet.lockstep_timeout_ms);
  const double realtime_limit_s = config_.duration_s + kRealtimeGraceS;
  Clock::time_point last_progress = Clock::now();
  std::uint64_t last_ticks = recorder_.ticks_recorded();
  Clock::time_point next_line = Clock::now() + (rejoined_ ? Clock::duration::zero() : Clock::duration(kStatusPeriod));
  while (true) {
    if (stop_requested_.load()) return EndReason::kInterrupted;
    comms_->wait(kWaitSliceS);
    drain();
    if (recorder_.complete()) return EndReason::kCompleted;
    if (recorder_.ticks_recorded() != last_ticks) {
      last_ticks = recorder_.ticks_recorded();
      last_progress = Clock::now();
    }
    if (!config_.lockstep && seconds_since(*mission_start_) > realtime_limit_s) {
      spdlog::error("the final tick ({}) was not complete {:g} s after the start; giving up",
                    recorder_.schedule().final_seq, realtime_limit_s);
      return EndReason::kMissionTimeout;
    }
    if (config_.lockstep && seconds_since(last_progress) > stall_limit_s) {
      spdlog::error("no control tick completed for {:g} s (lockstep stalled); giving up", stall_limit_s);
      return EndReason::kStalled;
    }
    if (Clock::now() >= next_line) {
      print_status();
      republish_running();
      next_line = Clock::now() + kStatusPeriod;
    }
  }
}

// 4. Stop the fleet; keep serving the command briefly while the last telemetry comes in.
void MissionRunner::stop_mission(EndReason reason) {
  end_reason_ = reason;
  publish(msg::kMissionStopped);
  enter(MissionPhase::kStopped);
  const Clock::time_point stop_published = Clock::now();
  spdlog::info("mission stopped ({}), epoch {}", end_reason_name(reason), epoch_);
  while (seconds_since(stop_published) < kStopLingerS) {
    comms_->wait(0.05);
    drain();
  }
}

}  // namespace flotilla::gateway
