#include "gateway/comms/gateway_comms.hpp"

#include <algorithm>
#include <cmath>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "common/dds/topics.hpp"
#include "common/fleet_capacity.hpp"
#include "flotillaPubSubTypes.h"

namespace flotilla::gateway {

using namespace eprosima::fastdds::dds;

namespace {

constexpr std::int32_t kTelemetryDepth = 64;  // per vessel: ~13 s at 5 Hz

Vector3 to_vector3(const std::array<double, 3>& a) { return Vector3(a[0], a[1], a[2]); }

// Fast DDS's default resource limits hold 10 instances, and these topics have one instance per
// vessel (up to kMaxVessels): lift the limits to the fleet's size, keeping the preset's depth.
DataReaderQos for_every_vessel(DataReaderQos qos) {
  const std::int32_t depth = std::max<std::int32_t>(qos.history().depth, 1);
  qos.resource_limits().max_instances = kMaxVessels;
  qos.resource_limits().max_samples_per_instance = depth;
  qos.resource_limits().max_samples = kMaxVessels * depth;
  qos.resource_limits().allocated_samples = std::min<std::int32_t>(kMaxVessels * depth, 1024);
  return qos;
}

// In batches on loan: Fast DDS 2.9.1 walks the reader's history on every take, so one take per
// sample costs the square of a backlog.
// With a recorder, every valid sample is also recorded as `topic`, before it is converted.
template <typename Sample, typename Record, typename Convert>
void take_all(DataReader* reader, std::vector<Record>& out, Convert convert, McapRecorder* recorder,
              RecordedTopic topic) {
  if (reader == nullptr) return;
  constexpr std::int32_t kBatch = 512;
  LoanableSequence<Sample> samples;
  SampleInfoSeq infos;
  while (reader->take(samples, infos, kBatch) == ReturnCode_t::RETCODE_OK) {
    for (LoanableCollection::size_type k = 0; k < infos.length(); ++k) {
      if (!infos[k].valid_data) continue;
      if (recorder != nullptr) recorder->record(topic, &samples[k], infos[k].source_timestamp.to_ns());
      out.push_back(convert(samples[k]));
    }
    const bool full = infos.length() == kBatch;
    reader->return_loan(samples, infos);
    if (!full) break;
  }
}

}  // namespace

VesselTruth to_vessel_truth(const msg::PlantTruth& s) {
  VesselTruth t;
  t.vessel_id = s.vessel_id();
  t.seq = s.seq();
  t.stamp_s = s.stamp_s();
  t.eta = to_vector3(s.eta());
  t.nu = to_vector3(s.nu());
  t.tau_applied_n = to_vector3(s.tau_applied());
  t.watchdog_tripped = s.watchdog_tripped();
  t.commands_saturated = s.commands_saturated();
  t.lost_cause = s.lost_cause();
  t.lost_stamp_s = s.lost_stamp_s();
  t.commands_heard = s.commands_heard();
  return t;
}

TelemetryRecord to_telemetry_record(const msg::Telemetry& s) {
  TelemetryRecord r;
  r.vessel_id = s.vessel_id();
  r.seq = s.seq();
  r.stamp_s = s.stamp_s();
  r.mode = s.mode();
  r.mode_reasons = s.mode_reasons();
  r.transition_count = s.transition_count();
  r.recent_transition_count = s.recent_transition_count();
  for (std::size_t k = 0; k < r.recent_transitions.size() && k < s.recent_transitions().size(); ++k) {
    const msg::ModeTransition& m = s.recent_transitions()[k];
    r.recent_transitions[k] = ModeTransitionRecord{m.stamp_s(), m.from_mode(), m.to_mode(), m.reason()};
  }
  r.cycles = s.cycles();
  r.overruns = s.overruns();
  r.rt_granted = s.rt_granted();
  r.rt_fifo_priority = s.rt_fifo_priority();
  r.wakeup_latency_max_us = s.wakeup_latency_max_us();
  r.compute_mean_us = s.compute_mean_us();
  r.compute_max_us = s.compute_max_us();
  r.neighbour_count = s.neighbour_count();
  const std::size_t heard = std::min<std::size_t>(s.neighbour_count(), r.neighbour_ids.size());
  std::copy_n(s.neighbour_ids().begin(), heard, r.neighbour_ids.begin());
  r.obstacle_count = s.obstacle_count();
  r.rejected_non_finite = s.rejected_non_finite();
  r.rejected_bad_id = s.rejected_bad_id();
  r.rejected_bad_stamp = s.rejected_bad_stamp();
  r.rejected_impossible = s.rejected_impossible();
  r.rejected_out_of_order = s.rejected_out_of_order();
  r.rejected_repeated = s.rejected_repeated();
  r.rejected_outside_window = s.rejected_outside_window();
  r.rejected_mission_refused = s.rejected_mission_refused();
  r.accepted_samples = s.accepted_samples();
  r.nav_states_delivered = s.nav_states_delivered();
  r.controller_faults = s.controller_faults();
  r.saturated_steps = s.saturated_steps();
  r.reentries = s.reentries();
  r.reentry_left_s = s.reentry_left_s();
  double theta_squared = 0.0;
  for (const double v : s.theta_hat()) theta_squared += v * v;
  r.theta_hat_norm = std::sqrt(theta_squared);
  r.mission_epoch = s.mission_epoch();
  r.sensor_heard = s.sensor_heard();
  return r;
}

NavRecord to_nav_record(const msg::NavState& s) { return NavRecord{s.vessel_id(), s.seq(), s.stamp_s(), s.mode()}; }

namespace {
dds::ParticipantOptions gateway_participant_options(const CommsOptions& options) {
  dds::ParticipantOptions p;
  p.domain_id = options.domain_id;
  p.transport = options.transport;
  p.participant_id = options.participant_id;
  p.name = "flotilla-gateway";
  p.network_namespaces = options.network_namespaces;
  p.discovery_server = options.discovery_server;
  p.vessels_per_host = options.vessels_per_host;
  p.security_dir = options.security_dir;
  p.security_identity = "gateway";
  p.peers = dds::fleet_participant_ids(options.vessel_count);
  dds::shm_capacity_for(dds::ShmRole::kGateway, options.vessel_count, p);
  return p;
}
}  // namespace

std::unique_ptr<GatewayComms> GatewayComms::create(const CommsOptions& options, std::string& error) {
  std::unique_ptr<GatewayComms> comms(new GatewayComms());
  dds::ParticipantOptions participant_options = gateway_participant_options(options);
  // Namespaces: nftables applies them; lockstep: the vessels, at simulated time, on their links only.
  if (options.faults != nullptr && options.faults->run_has_network_faults && !options.network_namespaces &&
      !options.lockstep) {
    comms->faults_ = std::make_shared<dds::faults::FaultTable>(options.faults->seed);
    comms->fault_schedule_ =
        std::make_unique<NetworkFaultSchedule>(options.faults->timeline, kFaultEndpointGateway, options.duration_s);
    if (!dds::faults::enable_fault_injection(participant_options, comms->faults_, error)) return nullptr;
  }
  comms->participant_ = dds::make_participant(participant_options, error);
  if (comms->participant_ == nullptr) return nullptr;
  DomainParticipant* p = comms->participant_;

  Topic* formation_topic = dds::make_topic<msg::FormationCommandPubSubType>(p, dds::kFormationTopic);
  Topic* truth_topic = dds::make_topic<msg::PlantTruthPubSubType>(p, dds::kTruthTopic);
  Topic* telemetry_topic = dds::make_topic<msg::TelemetryPubSubType>(p, dds::kTelemetryTopic);
  Topic* nav_topic = dds::make_topic<msg::NavStatePubSubType>(p, dds::kNavTopic);
  Topic* replay_topic = dds::make_topic<msg::PlantTruthPubSubType>(p, dds::kTruthReplayTopic);
  Topic* request_topic = dds::make_topic<msg::TruthReplayRequestPubSubType>(p, dds::kTruthReplayRequestTopic);
  if (!formation_topic || !truth_topic || !telemetry_topic || !nav_topic || !replay_topic || !request_topic) {
    error = "cannot create the gateway's DDS topics";
    return nullptr;  // the destructor destroys the participant
  }
  Publisher* publisher = p->create_publisher(dds::publisher_qos(dds::kGatewayPartition));
  Subscriber* vessel_subscriber = p->create_subscriber(dds::subscriber_qos(dds::kAnyVesselPartition));
  Subscriber* plant_subscriber = p->create_subscriber(dds::subscriber_qos(dds::kPlantPartition));
  if (!publisher || !vessel_subscriber || !plant_subscriber) {
    error = "cannot create the gateway's DDS publisher or subscribers";
    return nullptr;
  }
  comms->formation_writer_ = publisher->create_datawriter(formation_topic, dds::formation_writer_qos());
  comms->replay_request_writer_ = publisher->create_datawriter(request_topic, dds::replay_request_writer_qos());
  comms->truth_reader_ = plant_subscriber->create_datareader(truth_topic, for_every_vessel(dds::truth_reader_qos(options.lockstep)));
  comms->replay_reader_ = plant_subscriber->create_datareader(replay_topic, for_every_vessel(dds::replay_reader_qos()));
  comms->telemetry_reader_ =
      vessel_subscriber->create_datareader(telemetry_topic, for_every_vessel(dds::record_reader_qos(kTelemetryDepth)));
  comms->nav_reader_ =
      vessel_subscriber->create_datareader(nav_topic, for_every_vessel(dds::shore_nav_reader_qos()));
  if (!comms->formation_writer_ || !comms->replay_request_writer_ || !comms->truth_reader_ || !comms->replay_reader_ ||
      !comms->telemetry_reader_ || !comms->nav_reader_) {
    error = "cannot create the gateway's DDS writer or readers";
    return nullptr;
  }
  comms->waitset_.add(comms->truth_reader_);
  comms->waitset_.add(comms->replay_reader_);
  comms->waitset_.add(comms->telemetry_reader_);
  comms->waitset_.add(comms->nav_reader_);
  return comms;
}

GatewayComms::~GatewayComms() { shutdown(); }

void GatewayComms::shutdown() {
  waitset_.detach_all();
  if (participant_ != nullptr) dds::destroy_participant(participant_);
  participant_ = nullptr;
  formation_writer_ = replay_request_writer_ = nullptr;
  truth_reader_ = replay_reader_ = telemetry_reader_ = nav_reader_ = nullptr;
}

bool GatewayComms::publish(const msg::FormationCommand& command) {
  if (formation_writer_ == nullptr) return false;
  msg::FormationCommand copy = command;  // write() takes a non-const pointer
  if (recorder_ != nullptr) recorder_->record(RecordedTopic::kFormation, &copy, -1);
  return formation_writer_->write(&copy);
}

bool GatewayComms::wait_for_acknowledgments(double timeout_s) {
  if (formation_writer_ == nullptr) return false;
  const double whole = std::floor(timeout_s);
  const eprosima::fastrtps::Duration_t timeout(static_cast<std::int32_t>(whole),
                                               static_cast<std::uint32_t>((timeout_s - whole) * 1e9));
  return formation_writer_->wait_for_acknowledgments(timeout) == ReturnCode_t::RETCODE_OK;
}

int GatewayComms::formation_readers_matched() const {
  if (formation_writer_ == nullptr) return 0;
  PublicationMatchedStatus status;
  formation_writer_->get_publication_matched_status(status);
  return status.current_count;
}

void GatewayComms::take_truth(std::vector<VesselTruth>& out) {
  take_all<msg::PlantTruth>(truth_reader_, out, to_vessel_truth, recorder_, RecordedTopic::kTruth);
  if (fault_schedule_ && !out.empty()) fault_schedule_->apply(out.back().stamp_s, *faults_);
}
void GatewayComms::take_truth_replay(std::vector<VesselTruth>& out) {
  take_all<msg::PlantTruth>(replay_reader_, out, to_vessel_truth, recorder_, RecordedTopic::kTruthReplay);
}
bool GatewayComms::request_truth_replay(std::uint32_t request_id, std::uint64_t first_seq, std::uint64_t last_seq) {
  if (replay_request_writer_ == nullptr) return false;
  msg::TruthReplayRequest request;
  request.request_id(request_id);
  request.first_seq(first_seq);
  request.last_seq(last_seq);
  return replay_request_writer_->write(&request);
}
std::string GatewayComms::replay_reader_losses() const {
  if (replay_reader_ == nullptr) return "no replay reader";
  SampleLostStatus lost;
  SampleRejectedStatus rejected;
  replay_reader_->get_sample_lost_status(lost);
  replay_reader_->get_sample_rejected_status(rejected);
  return "DDS: " + std::to_string(lost.total_count) + " replayed samples lost, " + std::to_string(rejected.total_count) +
         " rejected";
}

bool GatewayComms::replay_server_matched() const {
  if (replay_request_writer_ == nullptr || replay_reader_ == nullptr) return false;
  PublicationMatchedStatus requests;
  replay_request_writer_->get_publication_matched_status(requests);
  SubscriptionMatchedStatus replay;
  replay_reader_->get_subscription_matched_status(replay);
  return requests.current_count > 0 && replay.current_count > 0;
}
void GatewayComms::take_telemetry(std::vector<TelemetryRecord>& out) {
  take_all<msg::Telemetry>(telemetry_reader_, out, to_telemetry_record, recorder_, RecordedTopic::kTelemetry);
}
void GatewayComms::take_nav(std::vector<NavRecord>& out) {
  take_all<msg::NavState>(nav_reader_, out, to_nav_record, recorder_, RecordedTopic::kNav);
}

}  // namespace flotilla::gateway
