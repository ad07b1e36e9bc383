#include "plant/app/command_intake.hpp"

#include <algorithm>
#include <fstream>

#include <spdlog/spdlog.h>

#include "common/results/timing_json.hpp"
#include "common/rt/mono_clock.hpp"

namespace flotilla::plant {

CommandIntake::CommandIntake(const PlantConfig& config, FleetPlant& plant, PlantComms& comms, SensorActuatorFaults* faults)
    : plant_(plant), comms_(comms), faults_(faults), lockstep_(config.lockstep) {
  if (config.dds.run_has_network_faults && config.lockstep) {  // on the vessels' commands, at simulated time
    lockstep_faults_ = std::make_unique<LockstepLinkFaults>(config.faults, kFaultEndpointPlant, config.duration_s,
                                                            config.control_rate_hz, config.dds.fault_seed);
    late_commands_.resize(plant_.vessel_count());
  }
  last_command_seq_.assign(plant_.vessel_count(), -1);
  last_applied_seq_.assign(plant_.vessel_count(), -1);
  latency_.resize(plant_.vessel_count());
  sent_.resize(plant_.vessel_count());
  rejects_.resize(plant_.vessel_count());
  saturation_logged_.assign(plant_.vessel_count(), false);
}

void CommandIntake::take_realtime(double now_s) { take(Take::kRealtime, now_s, -1); }
std::size_t CommandIntake::take_lockstep(long long tick) { return take(Take::kLockstep, plant_.time_s(), tick); }
void CommandIntake::discard() { take(Take::kDiscard, plant_.time_s(), -1); }

std::string CommandIntake::unanswered(long long tick) const {
  std::string ids;
  for (std::size_t i = 0; i < plant_.vessel_count(); ++i) {
    if (last_command_seq_[i] >= tick) continue;
    ids += (ids.empty() ? "" : ", ") + std::to_string(plant_.vessel(i).id);
  }
  return ids;
}

std::size_t CommandIntake::take(Take how, double now_s, long long tick) {
  std::size_t answered = 0;
  ReceivedCommand command;
  for (std::size_t i = 0; i < plant_.vessel_count(); ++i) {
    while (comms_.take_command(i, command)) {
      if (command.verdict != RejectReason::kAccepted) {  // another vessel's id, or non-finite thrust
        refuse(i, command.verdict, command.sensor_seq);
        continue;
      }
      if (how == Take::kDiscard || command.vessel_waiting) continue;  // mission over, or not started there
      const long long seq = command.sensor_seq;
      // Not a sample sent to this vessel (lately), an old tick's (lockstep), or out of order.
      const RejectReason screened = screen_command(sent_[i], seq, how == Take::kLockstep, tick, last_command_seq_[i]);
      if (screened != RejectReason::kAccepted) {
        refuse(i, screened, seq);
        continue;
      }
      latency_[i].on_command(static_cast<std::uint64_t>(seq), command.reception_ns);
      last_command_seq_[i] = seq;
      if (how == Take::kLockstep) {
        ++answered;  // it arrived: the tick may go on, whatever its link does to it
        if (!through_link(i, command, tick)) continue;
      }
      apply(i, seq, command.tau_n, now_s);
    }
  }
  return answered;
}

bool CommandIntake::through_link(std::size_t i, const ReceivedCommand& command, long long tick) {
  if (!lockstep_faults_) return true;
  const std::uint64_t late = lockstep_faults_->late_ticks(fault_endpoint_of_vessel(plant_.vessel(i).id),
                                                          static_cast<std::uint64_t>(command.sensor_seq));
  if (late == LockstepLinkFaults::kLost) return false;  // lost: the held command stays
  if (late == 0) return true;
  late_commands_[i].push_back(LateCommand{tick + static_cast<long long>(late), command.sensor_seq, command.tau_n});
  return false;
}

// The thrust a vessel's command asks for, through the actuator faults, held from now on.
void CommandIntake::apply(std::size_t i, long long seq, const Vector3& tau, double now_s) {
  const Vector3 delivered = faults_ ? faults_->deliver(plant_.vessel(i).id, plant_.time_s(), tau) : tau;
  plant_.apply_command(i, delivered, now_s);
  last_applied_seq_[i] = std::max(last_applied_seq_[i], seq);
  if (plant_.vessel(i).saturated_axes != 0 && !saturation_logged_[i]) {
    saturation_logged_[i] = true;
    spdlog::warn("vessel {}: a command asked [{:g}, {:g}, {:g}] (tick {}), more than plant.actuators: saturated (axes "
                 "0x{:x}); logged once, counted in PlantTruth.commands_saturated",
                 plant_.vessel(i).id, tau(0), tau(1), tau(2), seq, plant_.vessel(i).saturated_axes);
  }
}

void CommandIntake::refuse(std::size_t i, RejectReason reason, long long sensor_seq) {
  if (!rejects_[i].count(reason)) return;
  spdlog::warn("vessel {}: command refused ({}, answering sensor_seq {}{}); further refusals of this cause are counted, "
               "summed up at the end",
               plant_.vessel(i).id, reject_reason_name(reason), sensor_seq,
               reason == RejectReason::kOutsideWindow ? ": not a sample sent to it lately" : "");
}

void CommandIntake::log_rejections() const {
  for (std::size_t i = 0; i < rejects_.size(); ++i) {
    const RejectTally& t = rejects_[i];
    const PlantVessel& v = plant_.vessel(i);
    spdlog::info("vessel {}: commands refused {} (bad_id {}, non_finite {}, outside_window {}, out_of_order {}, "
                 "repeated {}); saturated {} of {} applied",
                 v.id, t.rejected(), t.of(RejectReason::kBadId), t.of(RejectReason::kNonFinite),
                 t.of(RejectReason::kOutsideWindow), t.of(RejectReason::kOutOfOrder), t.of(RejectReason::kRepeated),
                 v.commands_saturated, v.commands_received);
  }
}

// The newest command of each vessel delayed to this tick, unless a newer one is already applied
// (a late command does not overtake).
void CommandIntake::apply_late_commands(long long tick) {
  for (std::size_t i = 0; i < late_commands_.size(); ++i) {
    std::vector<LateCommand>& queue = late_commands_[i];
    const LateCommand* newest = nullptr;
    for (const LateCommand& c : queue) {
      if (c.apply_tick <= tick && (newest == nullptr || c.seq > newest->seq)) newest = &c;
    }
    if (newest != nullptr && newest->seq > last_applied_seq_[i]) apply(i, newest->seq, newest->tau, plant_.time_s());
    queue.erase(std::remove_if(queue.begin(), queue.end(), [tick](const LateCommand& c) { return c.apply_tick <= tick; }),
                queue.end());
  }
}

void CommandIntake::on_sample_sent(std::size_t index, std::uint64_t seq) {
  sent_[index].on_sent(seq);
  latency_[index].on_sample_sent(seq, rt::realtime_now_ns());
}

bool CommandIntake::write_latency_report(const std::string& path, bool lockstep, long rss_kib) {
  std::ofstream file(path);
  if (!file) return false;
  nlohmann::ordered_json vessels = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < latency_.size(); ++i) {
    ActuatorLatency& l = latency_[i];
    l.finish();
    vessels.push_back({{"id", plant_.vessel(i).id},
                       {"samples_sent", l.samples_sent()},
                       {"answered", l.answered()},
                       {"answered_late", l.late()},
                       {"unanswered", l.unanswered()},
                       {"sensor_to_actuator_us", histogram_json(l.histogram())}});
  }
  file << nlohmann::ordered_json{{"clock", lockstep ? "lockstep" : "realtime"}, {"rss_kib", rss_kib}, {"vessels", vessels}}
              .dump()
       << '\n';
  return static_cast<bool>(file);
}

}  // namespace flotilla::plant
