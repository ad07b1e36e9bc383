#include "plant/comms/plant_comms.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "common/dds/participant.hpp"
#include "common/dds/topics.hpp"
#include "flotillaPubSubTypes.h"
#include "harness/fault_transport.hpp"

namespace flotilla::plant {

using namespace eprosima::fastdds::dds;

namespace {

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

bool fail(std::string& error, const std::string& message) {
  error = message;
  return false;
}

}  // namespace

bool valid_command(const msg::ActuatorCommand& sample, std::int32_t vessel_id) {
  return command_verdict(sample, vessel_id) == RejectReason::kAccepted;
}

RejectReason command_verdict(const msg::ActuatorCommand& sample, std::int32_t vessel_id) {
  if (sample.vessel_id() != vessel_id) return RejectReason::kBadId;
  return finite3(sample.tau()) ? RejectReason::kAccepted : RejectReason::kNonFinite;
}

ReceivedCommand to_received_command(const msg::ActuatorCommand& sample, std::int64_t reception_ns) {
  ReceivedCommand c;
  const std::uint64_t seq = sample.sensor_seq();
  c.sensor_seq = seq > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()) ? -1 : static_cast<long long>(seq);
  c.tau_n = Vector3(sample.tau()[0], sample.tau()[1], sample.tau()[2]);
  c.vessel_waiting = sample.mode() == msg::kModeWaiting;
  c.reception_ns = reception_ns;
  return c;
}

msg::SensorState to_sensor_state(std::int32_t vessel_id, const SensorSample& s) {
  msg::SensorState sample;
  sample.vessel_id(vessel_id);
  sample.seq(s.seq);
  sample.stamp_s(s.stamp_s);
  sample.plant_send_ns(s.send_ns);
  sample.mission_running(s.mission_running);
  sample.eta({s.measured.eta(0), s.measured.eta(1), s.measured.eta(2)});
  sample.nu({s.measured.nu(0), s.measured.nu(1), s.measured.nu(2)});
  return sample;
}

msg::PlantTruth to_plant_truth(const PlantVessel& v, std::uint64_t seq, double stamp_s) {
  msg::PlantTruth truth;
  truth.vessel_id(v.id);
  truth.seq(seq);
  truth.stamp_s(stamp_s);
  truth.eta({v.state.eta(0), v.state.eta(1), v.state.eta(2)});
  truth.nu({v.state.nu(0), v.state.nu(1), v.state.nu(2)});
  truth.tau_applied({v.applied_tau_n(0), v.applied_tau_n(1), v.applied_tau_n(2)});
  truth.watchdog_tripped(v.watchdog_tripped);
  truth.commands_received(v.commands_received);
  truth.commands_saturated(v.commands_saturated);
  truth.saturated_axes(v.saturated_axes);
  truth.lost_cause(static_cast<std::uint8_t>(v.lost));
  truth.lost_stamp_s(v.lost_s);
  return truth;
}

PlantComms::PlantComms(const PlantConfig& config)
    : lockstep_(config.lockstep),
      lockstep_timeout_s_(config.dds.lockstep_timeout_ms / 1000.0),
      control_rate_hz_(config.control_rate_hz),
      faults_(config.faults) {
  for (const PlantVesselSpec& v : config.vessels) vessel_ids_.push_back(v.id);
  commands_heard_.assign(vessel_ids_.size(), false);
}

PlantComms::~PlantComms() { shutdown(); }

std::unique_ptr<PlantComms> PlantComms::create(const PlantConfig& config, std::string& error) {
  std::unique_ptr<PlantComms> comms(new PlantComms(config));
  dds::ParticipantOptions p;
  p.domain_id = config.dds.domain_id;
  dds::parse_transport_mode(config.dds.transport, p.transport);
  p.participant_id = dds::kPlantParticipantId;
  p.name = "flotilla-plant";
  p.security_dir = config.dds.security_dir;
  p.security_identity = "plant";
  p.network_namespaces = config.dds.network_namespaces;
  p.discovery_server = config.dds.discovery_server;
  p.vessels_per_host = config.dds.vessels_per_host;
  p.peers = dds::fleet_participant_ids(config.vessels.size());
  dds::shm_capacity_for(dds::ShmRole::kPlant, config.vessels.size(), p);
  // Network faults: nftables in namespaces; in lockstep each receiver at simulated time (the
  // plant's loop, and the vessels on theirs); otherwise the fault-injecting transport.
  if (config.dds.run_has_network_faults && !p.network_namespaces && !config.lockstep) {
    comms->fault_table_ = std::make_shared<dds::faults::FaultTable>(config.dds.fault_seed);
    comms->fault_schedule_ =
        std::make_unique<NetworkFaultSchedule>(comms->faults_, kFaultEndpointPlant, config.duration_s);
    if (!dds::faults::enable_fault_injection(p, comms->fault_table_, error)) return nullptr;
    spdlog::info("network faults in the scenario: UDP only, through the fault-injecting transport");
  }
  comms->participant_ = dds::make_participant(p, error);
  if (comms->participant_ == nullptr || !comms->make_entities(error)) return nullptr;
  return comms;
}

bool PlantComms::make_entities(std::string& error) {
  publisher_ = participant_->create_publisher(dds::publisher_qos(dds::kPlantPartition));
  vessel_subscriber_ = participant_->create_subscriber(dds::subscriber_qos(dds::kAnyVesselPartition));
  gateway_subscriber_ = participant_->create_subscriber(dds::subscriber_qos(dds::kGatewayPartition));
  if (publisher_ == nullptr || vessel_subscriber_ == nullptr || gateway_subscriber_ == nullptr)
    return fail(error, "cannot create the publisher and subscribers");
  for (const std::int32_t id : vessel_ids_) {
    if (!make_vessel_endpoints(id, error)) return false;
  }
  Topic* truth = dds::make_topic<msg::PlantTruthPubSubType>(participant_, dds::kTruthTopic);
  Topic* replay = dds::make_topic<msg::PlantTruthPubSubType>(participant_, dds::kTruthReplayTopic);
  Topic* requests = dds::make_topic<msg::TruthReplayRequestPubSubType>(participant_, dds::kTruthReplayRequestTopic);
  Topic* formation = dds::make_topic<msg::FormationCommandPubSubType>(participant_, dds::kFormationTopic);
  if (truth == nullptr || replay == nullptr || requests == nullptr || formation == nullptr)
    return fail(error, "cannot create the truth, truth replay and formation topics");
  truth_writer_ = publisher_->create_datawriter(truth, dds::truth_writer_qos(lockstep_));
  replay_writer_ = publisher_->create_datawriter(replay, dds::replay_writer_qos());
  replay_request_reader_ = gateway_subscriber_->create_datareader(requests, dds::replay_request_reader_qos());
  formation_reader_ = gateway_subscriber_->create_datareader(formation, dds::formation_reader_qos());
  if (truth_writer_ == nullptr || replay_writer_ == nullptr || replay_request_reader_ == nullptr || formation_reader_ == nullptr)
    return fail(error, "cannot create the truth, truth replay and formation endpoints");
  const auto history_ticks = static_cast<std::uint64_t>(dds::truth_history_depth(longest_gateway_outage_s(faults_), control_rate_hz_));
  truth_history_ = std::make_unique<TruthHistory<msg::PlantTruth>>(vessel_ids_, history_ticks);
  truth_publisher_ = std::make_unique<TruthPublisher>(truth_writer_, *truth_history_, !lockstep_, lockstep_timeout_s_);
  replay_server_ = std::make_unique<TruthReplayServer>(replay_request_reader_, replay_writer_, *truth_history_);
  waitset_.add(formation_reader_);
  return true;
}

bool PlantComms::make_vessel_endpoints(std::int32_t id, std::string& error) {
  Topic* sensor = dds::make_topic<msg::SensorStatePubSubType>(participant_, dds::sensor_topic_name(id));
  Topic* actuator = dds::make_topic<msg::ActuatorCommandPubSubType>(participant_, dds::actuator_topic_name(id));
  if (sensor == nullptr || actuator == nullptr) return fail(error, "cannot create the topics of vessel " + std::to_string(id));
  sensor_writers_.push_back(publisher_->create_datawriter(sensor, dds::state_writer_qos(lockstep_)));
  actuator_readers_.push_back(vessel_subscriber_->create_datareader(actuator, dds::state_reader_qos(lockstep_)));
  if (sensor_writers_.back() == nullptr || actuator_readers_.back() == nullptr)
    return fail(error, "cannot create the endpoints of vessel " + std::to_string(id));
  waitset_.add(actuator_readers_.back());
  return true;
}

void PlantComms::write_sensor(std::size_t index, const SensorSample& sample) {
  msg::SensorState out = to_sensor_state(vessel_ids_[index], sample);
  sensor_writers_[index]->write(&out);
}

void PlantComms::write_truth(std::size_t index, const PlantVessel& vessel, std::uint64_t seq, double stamp_s,
                             bool running) {
  msg::PlantTruth truth = to_plant_truth(vessel, seq, stamp_s);
  truth.commands_heard(commands_heard_[index]);
  truth_publisher_->publish(truth, running);
}

std::string PlantComms::link_status(std::size_t index) {
  const bool acknowledged =
      sensor_writers_[index]->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 0)) == ReturnCode_t::RETCODE_OK;
  PublicationMatchedStatus sensor_matched;
  sensor_writers_[index]->get_publication_matched_status(sensor_matched);
  SubscriptionMatchedStatus command_matched;
  SampleLostStatus lost;
  SampleRejectedStatus refused;
  actuator_readers_[index]->get_subscription_matched_status(command_matched);
  actuator_readers_[index]->get_sample_lost_status(lost);
  actuator_readers_[index]->get_sample_rejected_status(refused);
  return fmt::format("SensorState {} by {} reader(s); commands from {} writer(s), {} lost, {} rejected by Fast DDS",
                     acknowledged ? "acknowledged" : "not all acknowledged", sensor_matched.current_count,
                     command_matched.current_count, lost.total_count, refused.total_count);
}

bool PlantComms::take_command(std::size_t index, ReceivedCommand& out) {
  msg::ActuatorCommand command;
  SampleInfo info;
  while (actuator_readers_[index]->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    const RejectReason verdict = command_verdict(command, vessel_ids_[index]);
    if (verdict != RejectReason::kAccepted) {
      ++rejected_;
    } else {
      commands_heard_[index] = true;
    }
    out = to_received_command(command, info.reception_timestamp.to_ns());
    out.verdict = verdict;
    return true;
  }
  return false;
}

MissionState PlantComms::take_mission_state() {
  msg::FormationCommand command;
  SampleInfo info;
  while (formation_reader_->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    const MissionClaim current{have_mission_, mission_command_.epoch(), mission_command_.mission_state(),
                               mission_command_.vessel_count(), mission_command_.duration_s()};
    const MissionClaim incoming{true, command.epoch(), command.mission_state(), command.vessel_count(), command.duration_s()};
    const MissionVerdict verdict = judge_formation_command(current, incoming, have_mission_ && command == mission_command_);
    if (verdict == MissionVerdict::kSame) continue;
    if (verdict != MissionVerdict::kNew) {
      const RejectReason cause = verdict == MissionVerdict::kOlderEpoch ? RejectReason::kOutOfOrder : RejectReason::kMissionRefused;
      if (formation_rejects_.count(cause))
        spdlog::warn("FormationCommand of epoch {} refused ({}; the mission in force is epoch {}, {} vessels, {:g} s); "
                     "further refusals of this cause are counted, not logged",
                     command.epoch(), reject_reason_name(cause), current.epoch, current.vessel_count, current.duration_s);
      continue;
    }
    have_mission_ = true;
    mission_command_ = command;
    const std::uint8_t state = command.mission_state();
    mission_state_ = state == msg::kMissionRunning   ? MissionState::kRunning
                     : state == msg::kMissionStopped ? MissionState::kStopped
                                                     : MissionState::kWaiting;
  }
  return mission_state_;
}

void PlantComms::apply_network_faults(double t_s) {
  if (fault_schedule_) fault_schedule_->apply(t_s, *fault_table_);
}

void PlantComms::shutdown() {
  if (participant_ != nullptr && formation_rejects_.rejected() > 0)  // once: shutdown is idempotent
    spdlog::info("FormationCommands refused: {} with a lower epoch, {} mission_refused (epoch reused with other "
                 "content, or another vessel count or duration)",
                 formation_rejects_.of(RejectReason::kOutOfOrder), formation_rejects_.of(RejectReason::kMissionRefused));
  if (replay_server_) {
    replay_server_->stop();
    if (replay_server_->requests_served() > 0)
      spdlog::info("truth replay: {} requests served, {} samples replayed", replay_server_->requests_served(),
                   replay_server_->samples_replayed());
    replay_server_.reset();
  }
  if (truth_publisher_) {
    truth_publisher_->stop();
    if (truth_publisher_->dropped() > 0)
      spdlog::warn("{} truth samples dropped: {}", truth_publisher_->dropped(),
                   lockstep_ ? "not acknowledged by the gateway in time" : "the truth queue was full");
    truth_publisher_.reset();
  }
  waitset_.detach_all();
  if (participant_ != nullptr) dds::destroy_participant(participant_);
  participant_ = nullptr;
}

}  // namespace flotilla::plant
