// flotilla-plant: the water of the whole fleet as one DDS process. Integrates every vessel's
// dynamics at plant.step_hz (RK4, zero-order hold of each vessel's last command), publishes each
// vessel's SensorState at the control rate and the ground truth for recording, and zeroes a
// silent vessel's thrust (actuator watchdog). Clocks: realtime (the wall clock paces the steps)
// or lockstep (a tick advances when every vessel's command for it has arrived).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <vector>

#include "harness/lockstep_link_faults.hpp"
#include "common/config/process_options.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/reader_waitset.hpp"
#include "common/dds/topics.hpp"
#include "common/rt/mono_clock.hpp"
#include "common/rt/realtime_setup.hpp"
#include "harness/fault_transport.hpp"
#include "harness/network_fault_schedule.hpp"
#include "plant/app/truth_publisher.hpp"
#include "harness/sensor_actuator_faults.hpp"
#include "flotillaPubSubTypes.h"
#include "common/results/json_text.hpp"
#include "common/results/timing_json.hpp"
#include "plant/simulation/actuator_latency.hpp"
#include "plant/simulation/fleet_plant.hpp"

#include <fstream>

namespace {

using namespace eprosima::fastdds::dds;
namespace msg = flotilla::msg;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

class PlantProcess {
 public:
  PlantProcess(const flotilla::ProcessOptions& options) : options_(options), plant_(options.scenario) {}

  bool start(std::string& error) {
    const flotilla::Scenario& s = options_.scenario;
    flotilla::dds::ParticipantOptions p;
    p.domain_id = s.fleet.domain_id;
    flotilla::dds::parse_transport_mode(s.fleet.transport, p.transport);
    p.participant_id = flotilla::dds::kPlantParticipantId;
    p.name = "flotilla-plant";
    p.network_namespaces = s.fleet.network == "namespaces";
    p.namespace_peers = flotilla::dds::fleet_participant_ids(s.vessels.size());
    for (const flotilla::FaultSpec& f : s.faults) {
      if (flotilla::fault_class(f.kind) == flotilla::FaultClass::kSensorActuator && !sensor_faults_) {
        sensor_faults_ = std::make_unique<flotilla::SensorActuatorFaults>(s.faults, s.duration_s, s.fleet.fault_seed);
      }
    }
    const bool lockstep = options_.clock == flotilla::ClockMode::kLockstep;
    // Network faults: nftables in namespaces; in lockstep each receiver at simulated time (below, and
    // the vessels on theirs); otherwise the fault-injecting transport.
    if (flotilla::has_network_faults(s.faults) && lockstep) {  // on the vessels' commands, at simulated time
      lockstep_faults_ = std::make_unique<flotilla::LockstepLinkFaults>(s.faults, flotilla::kFaultEndpointPlant,
                                                                        s.duration_s, s.firmware.control_rate_hz,
                                                                        s.fleet.fault_seed);
      late_commands_.resize(plant_.vessel_count());
    }
    if (flotilla::has_network_faults(s.faults) && !p.network_namespaces && !lockstep) {
      faults_ = std::make_shared<flotilla::dds::faults::FaultTable>(s.fleet.fault_seed);
      fault_schedule_ = std::make_unique<flotilla::NetworkFaultSchedule>(s.faults, flotilla::kFaultEndpointPlant, s.duration_s);
      if (!flotilla::dds::faults::enable_fault_injection(p, faults_, error)) return false;
      spdlog::info("network faults in the scenario: UDP only, through the fault-injecting transport");
    }
    participant_ = flotilla::dds::make_participant(p, error);
    if (participant_ == nullptr) return false;
    publisher_ = participant_->create_publisher(flotilla::dds::publisher_qos(flotilla::dds::kPlantPartition));
    vessel_subscriber_ = participant_->create_subscriber(flotilla::dds::subscriber_qos(flotilla::dds::kAnyVesselPartition));
    gateway_subscriber_ = participant_->create_subscriber(flotilla::dds::subscriber_qos(flotilla::dds::kGatewayPartition));
    for (std::size_t i = 0; i < plant_.vessel_count(); ++i) {
      const std::int32_t id = plant_.vessel(i).id;
      Topic* sensor = flotilla::dds::make_topic<msg::SensorStatePubSubType>(participant_, flotilla::dds::sensor_topic_name(id));
      Topic* actuator = flotilla::dds::make_topic<msg::ActuatorCommandPubSubType>(participant_, flotilla::dds::actuator_topic_name(id));
      if (sensor == nullptr || actuator == nullptr) return fail(error, "cannot create the topics of vessel " + std::to_string(id));
      sensor_writers_.push_back(publisher_->create_datawriter(sensor, flotilla::dds::state_writer_qos(lockstep)));
      actuator_readers_.push_back(vessel_subscriber_->create_datareader(actuator, flotilla::dds::state_reader_qos(lockstep)));
      if (sensor_writers_.back() == nullptr || actuator_readers_.back() == nullptr)
        return fail(error, "cannot create the endpoints of vessel " + std::to_string(id));
      waitset_.add(actuator_readers_.back());
    }
    Topic* truth = flotilla::dds::make_topic<msg::PlantTruthPubSubType>(participant_, flotilla::dds::kTruthTopic);
    Topic* formation = flotilla::dds::make_topic<msg::FormationCommandPubSubType>(participant_, flotilla::dds::kFormationTopic);
    if (truth == nullptr || formation == nullptr) return fail(error, "cannot create the truth and formation topics");
    truth_writer_ = publisher_->create_datawriter(
        truth, flotilla::dds::truth_writer_qos(flotilla::dds::truth_history_depth(s.faults, s.firmware.control_rate_hz)));
    formation_reader_ = gateway_subscriber_->create_datareader(formation, flotilla::dds::formation_reader_qos());
    if (truth_writer_ == nullptr || formation_reader_ == nullptr) return fail(error, "cannot create the truth/formation endpoints");
    truth_publisher_ = std::make_unique<flotilla::plant::TruthPublisher>(truth_writer_, !lockstep);
    waitset_.add(formation_reader_);
    last_command_seq_.assign(plant_.vessel_count(), -1);
    last_applied_seq_.assign(plant_.vessel_count(), -1);
    latency_.resize(plant_.vessel_count());
    return true;
  }

  void stop() {
    if (truth_publisher_) {
      truth_publisher_->stop();
      if (truth_publisher_->dropped() > 0)
        spdlog::warn("{} truth samples dropped: the truth queue was full", truth_publisher_->dropped());
    }
    waitset_.detach_all();
    flotilla::dds::destroy_participant(participant_);
    participant_ = nullptr;
  }

  // Publishes the initial state until the gateway starts the mission. False if stopped first.
  bool wait_for_mission() {
    spdlog::info("waiting for the mission ({} vessels)", plant_.vessel_count());
    while (!g_stop) {
      publish_sensors(false);
      publish_truth();
      waitset_.wait(0.1);
      drain_formation();
      // Commands before the mission (vessels of a running mission, when this is a restarted
      // plant) are not for this water yet; taken, so that they do not keep the wait awake.
      drain_commands(plant_.time_s(), -2);
      if (mission_state_ == msg::kMissionRunning) return true;
      if (mission_state_ == msg::kMissionStopped) return false;
    }
    return false;
  }

  // Real time: resume from the checkpoint at `path` if there is a valid one (a restarted plant),
  // and write one there every kCheckpointTicks control ticks.
  void use_checkpoint(const std::string& path) {
    checkpoint_path_ = path;
    flotilla::PlantCheckpoint c;
    std::string why;
    std::vector<std::int32_t> ids;
    for (std::size_t i = 0; i < plant_.vessel_count(); ++i) ids.push_back(plant_.vessel(i).id);
    switch (flotilla::read_plant_checkpoint(path, ids, c, why)) {
      case flotilla::PlantCheckpointRead::kOk:
        plant_.restore(c);
        spdlog::info("resumed from checkpoint {} at t = {:.3f} s (tick {})", path, plant_.time_s(), plant_.tick());
        break;
      case flotilla::PlantCheckpointRead::kMissing:
        break;  // a fresh start
      case flotilla::PlantCheckpointRead::kCorrupt:
        spdlog::warn("checkpoint refused ({}); starting from the scenario's initial state", why);
        break;
    }
  }

  void run_realtime() {
    const flotilla::Scenario& s = options_.scenario;
    const std::int64_t step_ns = std::llround(1e9 / s.plant.step_hz);
    const double watchdog_s = s.plant.actuator_watchdog_ms / 1000.0;
    // A resumed plant starts at its checkpoint's step: its clock is set back by that much.
    std::int64_t start_ns = flotilla::rt::monotonic_now_ns() - plant_.step_index() * step_ns;
    plant_.reset_watchdog_clock(plant_.time_s());
    // A stall longer than this (the plant frozen, or the machine) is not caught up: stepping the
    // water faster than real time would leave every vessel's commands several ticks behind it,
    // which the formation law does not survive. The water pauses instead, and the clock moves on.
    const std::int64_t max_catch_up_ns = 2 * std::llround(1e9 / s.firmware.control_rate_hz);
    long long stalls = 0;
    std::int64_t paused_ns = 0;
    spdlog::info("mission running, real time, {} Hz plant, {} ticks", s.plant.step_hz, plant_.final_tick());
    while (!g_stop && mission_state_ != msg::kMissionStopped) {
      if (plant_.step_index() % plant_.substeps_per_tick() == 0) {
        publish_sensors(true);
        publish_truth();
        if (plant_.tick() >= plant_.final_tick()) break;
        drain_formation();
        if (!checkpoint_path_.empty() && plant_.tick() % kCheckpointTicks == 0) write_checkpoint();
      }
      const double now_s = static_cast<double>(flotilla::rt::monotonic_now_ns() - start_ns) * 1e-9;
      drain_commands(now_s, -1);
      plant_.update_watchdog(now_s, watchdog_s);
      plant_.step();
      const std::int64_t deadline_ns = start_ns + plant_.step_index() * step_ns;
      const std::int64_t late_ns = flotilla::rt::monotonic_now_ns() - deadline_ns;
      if (late_ns > max_catch_up_ns) {
        start_ns += late_ns;
        paused_ns += late_ns;
        ++stalls;
        continue;
      }
      flotilla::rt::sleep_until_ns(deadline_ns);
    }
    spdlog::info("mission done at t = {:.3f} s; {} stalls longer than {:.0f} ms paused the water for {:.3f} s in all",
                 plant_.time_s(), stalls, static_cast<double>(max_catch_up_ns) * 1e-6, static_cast<double>(paused_ns) * 1e-9);
  }

  void run_lockstep() {
    const flotilla::Scenario& s = options_.scenario;
    const double watchdog_s = s.plant.actuator_watchdog_ms / 1000.0;
    const double timeout_s = s.fleet.lockstep_timeout_ms / 1000.0;
    plant_.reset_watchdog_clock(0.0);
    long long timeouts = 0;
    spdlog::info("mission running, lockstep, {} ticks", plant_.final_tick());
    while (!g_stop && mission_state_ != msg::kMissionStopped) {
      const long long tick = plant_.tick();
      apply_late_commands(tick);
      publish_sensors(true);
      if (tick >= plant_.final_tick()) {
        publish_truth();
        break;
      }
      // Every vessel's command answering this tick, or the timeout.
      const std::int64_t give_up_ns = flotilla::rt::monotonic_now_ns() + std::llround(timeout_s * 1e9);
      std::size_t answered = drain_commands(plant_.time_s(), tick);
      while (answered < plant_.vessel_count() && !g_stop) {
        const std::int64_t left_ns = give_up_ns - flotilla::rt::monotonic_now_ns();
        if (left_ns <= 0) {
          ++timeouts;
          spdlog::warn("tick {}: {} of {} commands after {:.1f} s; holding the others", tick, answered,
                       plant_.vessel_count(), timeout_s);
          break;
        }
        waitset_.wait(std::min(0.05, static_cast<double>(left_ns) * 1e-9));
        answered += drain_commands(plant_.time_s(), tick);
        drain_formation();
      }
      plant_.update_watchdog(plant_.time_s(), watchdog_s);
      publish_truth();
      plant_.advance_tick();
    }
    spdlog::info("mission done at t = {:.3f} s; {} lockstep timeouts", plant_.time_s(), timeouts);
    if (lockstep_faults_)
      spdlog::info("network faults on the vessels' links to the plant: {} commands lost, {} late",
                   lockstep_faults_->lost(), lockstep_faults_->delayed());
  }

  // After the last tick: idle until the gateway stops the mission or a signal arrives.
  void idle_until_stopped() {
    while (!g_stop && mission_state_ != msg::kMissionStopped) {
      waitset_.wait(0.1);
      drain_formation();
      drain_commands(plant_.time_s(), -2);
    }
  }

  std::uint64_t rejected() const { return rejected_; }

  // Sensor-to-actuator latency per vessel as JSON (tools/flotilla timing reads it).
  bool write_latency_report(const std::string& path) {
    std::ofstream file(path);
    if (!file) return false;
    file << "{\"clock\": " << (options_.clock == flotilla::ClockMode::kLockstep ? "\"lockstep\"" : "\"realtime\"")
         << ", \"rss_kib\": " << rss_kib_ << ", \"vessels\": [";
    for (std::size_t i = 0; i < latency_.size(); ++i) {
      flotilla::ActuatorLatency& l = latency_[i];
      l.finish();
      file << (i ? ",\n  " : "\n  ") << "{\"id\": " << plant_.vessel(i).id << ", \"samples_sent\": " << l.samples_sent()
           << ", \"answered\": " << l.answered() << ", \"answered_late\": " << l.late()
           << ", \"unanswered\": " << l.unanswered()
           << ", \"sensor_to_actuator_us\": " << flotilla::histogram_json(l.histogram()) << "}";
    }
    file << "]}\n";
    return static_cast<bool>(file);
  }
  void note_rss(long rss_kib) { rss_kib_ = rss_kib; }

 private:
  static constexpr long long kCheckpointTicks = 10;  // 10 Hz at the paper's 100 Hz

  void write_checkpoint() {
    std::string error;
    if (!flotilla::write_plant_checkpoint(checkpoint_path_, plant_.checkpoint(), error) && !checkpoint_warned_) {
      spdlog::warn("cannot write the checkpoint: {} (warned once)", error);
      checkpoint_warned_ = true;
    }
  }

  bool fail(std::string& error, const std::string& message) {
    error = message;
    return false;
  }

  void publish_sensors(bool running) {
    if (fault_schedule_ && running) fault_schedule_->apply(plant_.time_s(), *faults_);
    const std::int64_t now_ns = flotilla::rt::monotonic_now_ns();
    const unsigned long long seq = running ? static_cast<unsigned long long>(plant_.tick()) : 0ULL;
    for (std::size_t i = 0; i < plant_.vessel_count(); ++i) {
      flotilla::VesselState measured = plant_.measure(i);
      if (sensor_faults_ && running) {
        // Lockstep sends it anyway (the tick would wait for it); the vessel drops it (LockstepLinkFaults).
        if (options_.clock != flotilla::ClockMode::kLockstep && sensor_faults_->dropped(plant_.vessel(i).id, plant_.time_s())) continue;
        measured = sensor_faults_->corrupt(plant_.vessel(i).id, plant_.time_s(), measured);
      }
      msg::SensorState sample;
      sample.vessel_id(plant_.vessel(i).id);
      sample.seq(seq);
      sample.stamp_s(running ? plant_.time_s() : 0.0);
      sample.plant_send_ns(now_ns);
      sample.mission_running(running);
      sample.eta({measured.eta(0), measured.eta(1), measured.eta(2)});
      sample.nu({measured.nu(0), measured.nu(1), measured.nu(2)});
      sensor_writers_[i]->write(&sample);
      if (running) latency_[i].on_sample_sent(seq, flotilla::rt::realtime_now_ns());
    }
  }

  void publish_truth() {
    for (std::size_t i = 0; i < plant_.vessel_count(); ++i) {
      const flotilla::PlantVessel& v = plant_.vessel(i);
      msg::PlantTruth truth;
      truth.vessel_id(v.id);
      truth.seq(static_cast<unsigned long long>(plant_.tick()));
      truth.stamp_s(plant_.time_s());
      truth.eta({v.state.eta(0), v.state.eta(1), v.state.eta(2)});
      truth.nu({v.state.nu(0), v.state.nu(1), v.state.nu(2)});
      truth.tau_applied({v.applied_tau_n(0), v.applied_tau_n(1), v.applied_tau_n(2)});
      truth.watchdog_tripped(v.watchdog_tripped);
      truth.commands_received(v.commands_received);
      truth.commands_saturated(v.commands_saturated);
      truth.saturated_axes(v.saturated_axes);
      truth.lost_cause(static_cast<std::uint8_t>(v.lost));
      truth.lost_stamp_s(v.lost_s);
      truth_publisher_->publish(truth);
    }
  }

  // Takes every pending command; applies the valid ones. In lockstep (tick >= 0) only commands
  // answering `tick` are applied; returns how many vessels answered it. tick == -1: real time.
  std::size_t drain_commands(double now_s, long long tick) {
    std::size_t answered = 0;
    msg::ActuatorCommand command;
    SampleInfo info;
    for (std::size_t i = 0; i < actuator_readers_.size(); ++i) {
      while (actuator_readers_[i]->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const bool valid = command.vessel_id() == plant_.vessel(i).id && finite3(command.tau());
        const long long seq = static_cast<long long>(command.sensor_seq());
        if (!valid) {
          ++rejected_;
          continue;
        }
        if (tick == -2 || command.mode() == msg::kModeWaiting) continue;  // mission over, or not started there
        if (tick >= 0 && seq != tick) continue;  // lockstep: an old tick's command
        if (tick == -1 && seq < last_command_seq_[i]) continue;  // real time: out of order
        latency_[i].on_command(command.sensor_seq(), info.reception_timestamp.to_ns());
        last_command_seq_[i] = seq;
        const flotilla::Vector3 tau(command.tau()[0], command.tau()[1], command.tau()[2]);
        if (tick >= 0) {
          ++answered;  // it arrived: the tick may go on, whatever its link does to it
          if (lockstep_faults_) {
            const std::uint64_t late =
                lockstep_faults_->late_ticks(flotilla::fault_endpoint_of_vessel(plant_.vessel(i).id), static_cast<std::uint64_t>(seq));
            if (late == flotilla::LockstepLinkFaults::kLost) continue;  // lost: the held command stays
            if (late > 0) {
              late_commands_[i].push_back(LateCommand{tick + static_cast<long long>(late), seq, tau});
              continue;
            }
          }
        }
        apply_command(i, seq, tau, now_s);
      }
    }
    return answered;
  }

  // The thrust a vessel's command asks for, through the actuator faults, held from now on.
  void apply_command(std::size_t i, long long seq, flotilla::Vector3 tau, double now_s) {
    if (sensor_faults_) tau = sensor_faults_->deliver(plant_.vessel(i).id, plant_.time_s(), tau);
    plant_.apply_command(i, tau, now_s);
    last_applied_seq_[i] = std::max(last_applied_seq_[i], seq);
  }

  // Lockstep with network faults: the commands whose link delays them to this tick; the newest
  // of each vessel, unless a newer one is already applied (a late command does not overtake).
  void apply_late_commands(long long tick) {
    for (std::size_t i = 0; i < late_commands_.size(); ++i) {
      std::vector<LateCommand>& queue = late_commands_[i];
      const LateCommand* newest = nullptr;
      for (const LateCommand& c : queue) {
        if (c.apply_tick <= tick && (newest == nullptr || c.seq > newest->seq)) newest = &c;
      }
      if (newest != nullptr && newest->seq > last_applied_seq_[i]) apply_command(i, newest->seq, newest->tau, plant_.time_s());
      queue.erase(std::remove_if(queue.begin(), queue.end(), [tick](const LateCommand& c) { return c.apply_tick <= tick; }),
                  queue.end());
    }
  }

  void drain_formation() {
    msg::FormationCommand command;
    SampleInfo info;
    while (formation_reader_->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && command.epoch() >= last_epoch_) {
        last_epoch_ = command.epoch();
        mission_state_ = command.mission_state();
      }
    }
  }

  const flotilla::ProcessOptions& options_;
  flotilla::FleetPlant plant_;
  DomainParticipant* participant_ = nullptr;
  Publisher* publisher_ = nullptr;
  Subscriber* vessel_subscriber_ = nullptr;
  Subscriber* gateway_subscriber_ = nullptr;
  std::vector<DataWriter*> sensor_writers_;
  std::vector<DataReader*> actuator_readers_;
  DataWriter* truth_writer_ = nullptr;
  std::unique_ptr<flotilla::plant::TruthPublisher> truth_publisher_;  // writes truth_writer_ off the loop
  std::shared_ptr<flotilla::dds::faults::FaultTable> faults_;  // the scenario's network faults, if any
  std::unique_ptr<flotilla::NetworkFaultSchedule> fault_schedule_;
  std::unique_ptr<flotilla::SensorActuatorFaults> sensor_faults_;  // the scenario's sensor and actuator faults
  std::string checkpoint_path_;  // empty: none
  bool checkpoint_warned_ = false;
  DataReader* formation_reader_ = nullptr;
  flotilla::dds::ReaderWaitSet waitset_;
  std::vector<long long> last_command_seq_;
  std::vector<long long> last_applied_seq_;
  // Lockstep with network faults: the vessels' links to the plant, and the commands they delay.
  struct LateCommand {
    long long apply_tick = 0;
    long long seq = 0;
    flotilla::Vector3 tau = flotilla::Vector3::Zero();
  };
  std::unique_ptr<flotilla::LockstepLinkFaults> lockstep_faults_;
  std::vector<std::vector<LateCommand>> late_commands_;  // per vessel
  std::uint32_t last_epoch_ = 0;
  std::uint8_t mission_state_ = msg::kMissionWaiting;
  std::uint64_t rejected_ = 0;
  std::vector<flotilla::ActuatorLatency> latency_;
  long rss_kib_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  auto options = flotilla::parse_process_options(argc, argv, "flotilla-plant", {"--timing-out", "--checkpoint"}, {});
  if (!options) return 2;
  spdlog::set_pattern("[%H:%M:%S.%e] [plant] [%l] %v");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // Real time: Fast DDS's threads (created with the participant) inherit this thread's
  // scheduling: the comms priority, below the loop, so that a vessel's command is taken in
  // without delay. Lockstep runs flat out: there, it would only starve the shore side.
  const flotilla::RealtimeSpec& rt_spec = options->scenario.plant.realtime;
  const bool lockstep = options->clock == flotilla::ClockMode::kLockstep;
  flotilla::rt::RealtimeGrant comms_grant;
  flotilla::rt::apply_thread_realtime(
      flotilla::rt::RealtimeRequest{false, lockstep ? 0 : rt_spec.comms_fifo_priority, lockstep ? -1 : rt_spec.comms_cpu, 0},
      comms_grant);
  for (const auto& warning : comms_grant.warnings) spdlog::warn("DDS threads: {}", warning);
  PlantProcess plant(*options);
  const auto checkpoint = options->extra.find("--checkpoint");
  if (checkpoint != options->extra.end() && !lockstep) plant.use_checkpoint(checkpoint->second);
  std::string error;
  if (!plant.start(error)) {
    spdlog::error("{}", error);
    plant.stop();
    return 1;
  }
  // The loop runs on this thread: raise it now, after the participant exists (Fast DDS's threads
  // stay at the comms priority).
  flotilla::rt::RealtimeRequest realtime{rt_spec.lock_memory, rt_spec.fifo_priority, rt_spec.cpu,
                                         static_cast<std::size_t>(rt_spec.prefault_stack_kib * 1024.0)};
  flotilla::rt::RealtimeGrant grant;
  flotilla::rt::lock_process_memory(realtime, grant);
  flotilla::rt::apply_thread_realtime(realtime, grant);
  for (const auto& warning : grant.warnings) spdlog::warn("{}", warning);
  spdlog::info("loop thread: SCHED_FIFO {}, memory locked {}", grant.fifo ? std::to_string(grant.fifo_priority) : "no",
               grant.memory_locked ? "yes" : "no");
  if (plant.wait_for_mission()) {
    if (options->clock == flotilla::ClockMode::kLockstep) plant.run_lockstep();
    else plant.run_realtime();
    plant.idle_until_stopped();
  }
  spdlog::info("stopping; {} invalid commands rejected", plant.rejected());
  const auto timing_out = options->extra.find("--timing-out");
  if (timing_out != options->extra.end()) {
    plant.note_rss(flotilla::rt::process_rss_kib());
    if (!plant.write_latency_report(timing_out->second)) spdlog::error("cannot write {}", timing_out->second);
  }
  plant.stop();
  return 0;
}
