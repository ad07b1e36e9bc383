#include "plant/app/plant_loop.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/rt/mono_clock.hpp"
#include "plant/simulation/plant_checkpoint.hpp"

namespace flotilla::plant {

namespace {

std::unique_ptr<SensorActuatorFaults> make_sensor_faults(const PlantConfig& config) {
  for (const FaultSpec& f : config.faults) {
    if (fault_class(f.kind) == FaultClass::kSensorActuator)
      return std::make_unique<SensorActuatorFaults>(config.faults, config.duration_s, config.dds.fault_seed);
  }
  return nullptr;
}

}  // namespace

void resume_from_checkpoint(FleetPlant& plant, const std::string& path) {
  PlantCheckpoint c;
  std::string why;
  std::vector<std::int32_t> ids;
  for (std::size_t i = 0; i < plant.vessel_count(); ++i) ids.push_back(plant.vessel(i).id);
  switch (read_plant_checkpoint(path, ids, c, why)) {
    case PlantCheckpointRead::kOk:
      plant.restore(c);
      spdlog::info("resumed from checkpoint {} at t = {:.3f} s (tick {})", path, plant.time_s(), plant.tick());
      break;
    case PlantCheckpointRead::kMissing:
      break;  // a fresh start
    case PlantCheckpointRead::kCorrupt:
      spdlog::warn("checkpoint refused ({}); starting from the scenario's initial state", why);
      break;
  }
}

PlantLoop::PlantLoop(const PlantConfig& config, FleetPlant& plant, PlantComms& comms, const volatile std::sig_atomic_t& stop)
    : config_(config),
      plant_(plant),
      comms_(comms),
      stop_(stop),
      sensor_faults_(make_sensor_faults(config)),
      outgoing_(config.faults, kFaultEndpointPlant, config.duration_s),
      intake_(config, plant, comms, sensor_faults_.get()),
      sent_(config.lockstep ? plant.vessel_count() : 0) {}

bool PlantLoop::wait_for_mission() {
  spdlog::info("waiting for the mission ({} vessels)", plant_.vessel_count());
  while (!stop_) {
    write_sensors(false);
    write_truth(false);
    comms_.wait(0.1);
    mission_ = comms_.take_mission_state();
    // Commands before the mission (vessels of a running mission, when this is a restarted
    // plant) are not for this water yet; taken, so that they do not keep the wait awake.
    intake_.discard();
    if (mission_ == MissionState::kRunning) return true;
    if (mission_ == MissionState::kStopped) return false;
  }
  return false;
}

void PlantLoop::run_realtime() {
  const std::int64_t step_ns = std::llround(1e9 / config_.step_hz);
  const double watchdog_s = config_.actuator_watchdog_ms / 1000.0;
  // A resumed plant starts at its checkpoint's step: its clock is set back by that much.
  std::int64_t start_ns = rt::monotonic_now_ns() - plant_.step_index() * step_ns;
  plant_.reset_watchdog_clock(plant_.time_s());
  // A stall longer than this (the plant frozen, or the machine) is not caught up: stepping the
  // water faster than real time would leave every vessel's commands several ticks behind it,
  // which the formation law does not survive. The water pauses instead, and the clock moves on.
  const std::int64_t max_catch_up_ns = 2 * std::llround(1e9 / config_.control_rate_hz);
  long long stalls = 0;
  std::int64_t paused_ns = 0;
  spdlog::info("mission running, real time, {} Hz plant, {} ticks", config_.step_hz, plant_.final_tick());
  while (running()) {
    if (plant_.step_index() % plant_.substeps_per_tick() == 0) {  // write
      write_sensors(true);
      write_truth(true);
      if (plant_.tick() >= plant_.final_tick()) break;
      mission_ = comms_.take_mission_state();
      if (!checkpoint_path_.empty() && plant_.tick() % kCheckpointTicks == 0) write_checkpoint();
    }
    const double now_s = static_cast<double>(rt::monotonic_now_ns() - start_ns) * 1e-9;
    intake_.take_realtime(now_s);  // read
    plant_.update_watchdog(now_s, watchdog_s);
    plant_.step();  // update
    const std::int64_t deadline_ns = start_ns + plant_.step_index() * step_ns;
    const std::int64_t late_ns = rt::monotonic_now_ns() - deadline_ns;
    if (late_ns > max_catch_up_ns) {
      start_ns += late_ns;
      paused_ns += late_ns;
      ++stalls;
      continue;
    }
    rt::sleep_until_ns(deadline_ns);
  }
  spdlog::info("mission done at t = {:.3f} s; {} stalls longer than {:.0f} ms paused the water for {:.3f} s in all",
               plant_.time_s(), stalls, static_cast<double>(max_catch_up_ns) * 1e-6, static_cast<double>(paused_ns) * 1e-9);
}

void PlantLoop::run_lockstep() {
  const double watchdog_s = config_.actuator_watchdog_ms / 1000.0;
  const double timeout_s = config_.dds.lockstep_timeout_ms / 1000.0;
  plant_.reset_watchdog_clock(0.0);
  long long timeouts = 0;
  spdlog::info("mission running, lockstep, {} ticks", plant_.final_tick());
  while (running()) {
    const long long tick = plant_.tick();
    intake_.apply_late_commands(tick);
    write_sensors(true);
    if (tick >= plant_.final_tick()) {
      write_truth(true);
      break;
    }
    if (!await_commands(tick, timeout_s)) ++timeouts;  // read
    plant_.update_watchdog(plant_.time_s(), watchdog_s);
    write_truth(true);
    plant_.advance_tick();  // update
  }
  spdlog::info("mission done at t = {:.3f} s; {} lockstep timeouts, {} ticks asked again", plant_.time_s(), timeouts,
               ticks_asked_again_);
  if (const LockstepLinkFaults* faults = intake_.lockstep_faults())
    spdlog::info("network faults on the vessels' links to the plant: {} commands lost, {} late", faults->lost(),
                 faults->delayed());
}

bool PlantLoop::await_commands(long long tick, double timeout_s) {
  const std::int64_t start_ns = rt::monotonic_now_ns();
  const std::int64_t give_up_ns = start_ns + std::llround(timeout_s * 1e9);
  std::int64_t ask_again_ns = start_ns + std::llround(kAskAgainAfterS * 1e9);
  bool asked = false;
  std::size_t answered = intake_.take_lockstep(tick);
  while (answered < plant_.vessel_count() && !stop_) {
    const std::int64_t now_ns = rt::monotonic_now_ns();
    if (now_ns >= ask_again_ns) {
      ask_again(tick, static_cast<double>(now_ns - start_ns) * 1e-9);
      ask_again_ns = now_ns + std::llround(kAskAgainAfterS * 1e9);
      if (!asked) ++ticks_asked_again_;
      asked = true;
    }
    const std::int64_t left_ns = give_up_ns - now_ns;
    if (left_ns <= 0) {
      spdlog::warn("tick {}: {} of {} commands after {:.1f} s (none from vessel {}); holding the others", tick, answered,
                   plant_.vessel_count(), timeout_s, intake_.unanswered(tick));
      return false;
    }
    comms_.wait(std::min(0.05, static_cast<double>(left_ns) * 1e-9));
    answered += intake_.take_lockstep(tick);
    mission_ = comms_.take_mission_state();
  }
  return true;
}

void PlantLoop::ask_again(long long tick, double waited_s) {
  std::string ids;
  for (std::size_t i = 0; i < plant_.vessel_count() && i < sent_.size(); ++i) {
    if (intake_.answered(i, tick)) continue;
    if (waited_s > 1.5 * kAskAgainAfterS)  // from the second question on
      spdlog::info("tick {}: vessel {}: {}", tick, plant_.vessel(i).id, comms_.link_status(i));
    comms_.write_sensor(i, sent_[i]);
    ids += (ids.empty() ? "" : ", ") + std::to_string(plant_.vessel(i).id);
  }
  spdlog::info("tick {}: no command from vessel(s) {} after {:.1f} s; their SensorState sent again", tick, ids, waited_s);
}

void PlantLoop::idle_until_stopped() {
  while (running()) {
    comms_.wait(0.1);
    mission_ = comms_.take_mission_state();
    intake_.discard();
  }
}

void PlantLoop::record_faults() {
  if (!fault_record_) return;
  const double t_s = plant_.time_s();
  // namespaces: nftables applies the network faults, on the launcher's clock
  const std::uint64_t network = config_.dds.network_namespaces ? 0 : outgoing_.active_mask(t_s);
  fault_record_->update(network | active_faults(config_.faults, FaultClass::kSensorActuator, t_s, config_.duration_s), t_s);
}

void PlantLoop::write_sensors(bool running) {
  if (running) comms_.apply_network_faults(plant_.time_s());
  if (running) record_faults();
  SensorSample sample;
  sample.send_ns = rt::monotonic_now_ns();
  sample.seq = running ? static_cast<std::uint64_t>(plant_.tick()) : 0ULL;
  sample.stamp_s = running ? plant_.time_s() : 0.0;
  sample.mission_running = running;
  for (std::size_t i = 0; i < plant_.vessel_count(); ++i) {
    sample.measured = plant_.measure(i);
    if (sensor_faults_ && running) {
      const std::int32_t id = plant_.vessel(i).id;
      // Lockstep sends it anyway (the tick would wait for it); the vessel drops it (LockstepLinkFaults).
      if (!config_.lockstep && sensor_faults_->dropped(id, plant_.time_s())) continue;
      sample.measured = sensor_faults_->corrupt(id, plant_.time_s(), sample.measured);
    }
    comms_.write_sensor(i, sample);
    if (running) intake_.on_sample_sent(i, sample.seq);
    if (config_.lockstep) sent_[i] = sample;
  }
}

void PlantLoop::write_truth(bool running) {
  const auto seq = static_cast<std::uint64_t>(plant_.tick());
  for (std::size_t i = 0; i < plant_.vessel_count(); ++i)
    comms_.write_truth(i, plant_.vessel(i), seq, plant_.time_s(), running);
}

void PlantLoop::write_checkpoint() {
  std::string error;
  if (!write_plant_checkpoint(checkpoint_path_, plant_.checkpoint(), error) && !checkpoint_warned_) {
    spdlog::warn("cannot write the checkpoint: {} (warned once)", error);
    checkpoint_warned_ = true;
  }
}

}  // namespace flotilla::plant
