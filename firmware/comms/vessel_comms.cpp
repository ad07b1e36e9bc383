#include "firmware/comms/vessel_comms.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "common/dds/participant.hpp"
#include "common/dds/reader_waitset.hpp"
#include "common/dds/topics.hpp"
#include "firmware/comms/vessel_comms_impl.hpp"
#include "flotillaPubSubTypes.h"

namespace flotilla {

using namespace eprosima::fastdds::dds;

VesselComms::VesselComms(const VesselCommsConfig& config, VesselHarness* harness, VesselMailboxes& mailboxes,
                         TransitionRing& transitions, DurableWriter* writer)
    : impl_(new Impl(config, harness, mailboxes, transitions, writer)) {}

VesselComms::~VesselComms() {
  stop();
  delete impl_;
}

bool VesselComms::start(std::string& error) {
  Impl& d = *impl_;
  if (d.lockstep && (d.harness == nullptr || !d.harness->lockstep())) {
    error = "the lockstep clock needs the simulation harness (this flotilla-vessel was built with FLOTILLA_HARNESS=OFF)";
    return false;
  }
  dds::ParticipantOptions p;
  p.domain_id = d.config.domain_id;
  dds::parse_transport_mode(d.config.transport, p.transport);
  p.participant_id = dds::vessel_participant_id(d.config.vessel_id);
  p.name = "flotilla-vessel-" + std::to_string(d.config.vessel_id);
  p.security_dir = d.config.security_dir;
  p.security_identity = dds::vessel_partition(d.config.vessel_id);  // "vessel_3": its identity in the keys
  p.network_namespaces = d.config.network_namespaces;
  p.discovery_server = d.config.discovery_server;
  p.vessels_per_host = d.config.vessels_per_host;
  p.peers = dds::fleet_participant_ids(d.config.fleet_vessel_count);
  dds::shm_capacity_for(dds::ShmRole::kVessel, d.config.fleet_vessel_count, p);
  if (d.harness != nullptr && !d.harness->prepare_participant(p, error)) return false;
  d.participant = dds::make_participant(p, error);
  if (d.participant == nullptr) return false;
  Publisher* publisher = d.participant->create_publisher(dds::publisher_qos(dds::vessel_partition(d.config.vessel_id)));
  Subscriber* plant = d.participant->create_subscriber(dds::subscriber_qos(dds::kPlantPartition));
  Subscriber* vessels = d.participant->create_subscriber(
      dds::other_vessels_subscriber_qos(d.config.vessel_id, static_cast<std::int32_t>(d.config.fleet_vessel_count)));
  Subscriber* gateway = d.participant->create_subscriber(dds::subscriber_qos(dds::kGatewayPartition));
  Topic* sensor = dds::make_topic<msg::SensorStatePubSubType>(d.participant, dds::sensor_topic_name(d.config.vessel_id));
  Topic* actuator = dds::make_topic<msg::ActuatorCommandPubSubType>(d.participant, dds::actuator_topic_name(d.config.vessel_id));
  Topic* nav = dds::make_topic<msg::NavStatePubSubType>(d.participant, dds::kNavTopic);
  Topic* formation = dds::make_topic<msg::FormationCommandPubSubType>(d.participant, dds::kFormationTopic);
  Topic* telemetry = dds::make_topic<msg::TelemetryPubSubType>(d.participant, dds::kTelemetryTopic);
  if (!publisher || !plant || !vessels || !gateway || !sensor || !actuator || !nav || !formation || !telemetry) {
    error = "cannot create the vessel's topics";
    return false;
  }
  if (!d.nearby.create(d.participant, nav, d.config.vessel_id, d.config.neighbourhood, error)) return false;
  d.sensor_reader = plant->create_datareader(sensor, dds::state_reader_qos(d.lockstep));
  d.nav_reader = vessels->create_datareader(d.nearby.topic(nav), dds::state_reader_qos(d.lockstep));
  d.formation_reader = gateway->create_datareader(formation, dds::formation_reader_qos());
  d.actuator_writer = publisher->create_datawriter(actuator, dds::state_writer_qos(d.lockstep));
  d.nav_writer = publisher->create_datawriter(nav, dds::nav_writer_qos(d.lockstep));
  d.telemetry_writer = publisher->create_datawriter(telemetry, dds::record_writer_qos(64));
  if (!d.sensor_reader || !d.nav_reader || !d.formation_reader || !d.actuator_writer || !d.nav_writer ||
      !d.telemetry_writer) {
    error = "cannot create the vessel's readers and writers";
    return false;
  }
  d.command.vessel_id(d.config.vessel_id);
  d.nav.vessel_id(d.config.vessel_id);
  d.telemetry.vessel_id(d.config.vessel_id);
  attach_readers();
  return true;
}

// Real time: the receive thread's WaitSet wakes it for each sample; lockstep: the listener, once
// every reader is there (a sample that came before is taken on the receive thread's next turn).
void VesselComms::attach_readers() {
  Impl& d = *impl_;
  if (d.lockstep) d.listener.emplace(*this);
  for (DataReader* reader : {d.sensor_reader, d.nav_reader, d.formation_reader}) {
    if (d.listener)
      reader->set_listener(&*d.listener, StatusMask::data_available());
    else
      d.waitset.add(reader);
  }
}

void VesselComms::take_formation_commands() {
  Impl& d = *impl_;
  SampleInfo info;
  msg::FormationCommand formation;
  while (d.formation_reader->take_next_sample(&formation, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    MissionSnapshot mission;
    if (!to_mission(formation, d.config.vessel_id, mission)) {
      rejects_.count(RejectReason::kImpossible);
      continue;
    }
    switch (judge_formation_command(mission_claim(d.mission), mission_claim(mission), formation == d.mission_command)) {
      case MissionVerdict::kNew:
        d.mission = mission;
        d.mission_command = formation;
        d.mailboxes.mission.write(mission);
        mission_epoch_.store(mission.epoch, std::memory_order_relaxed);
        rejects_.count(RejectReason::kAccepted);
        break;
      case MissionVerdict::kSame: rejects_.count(RejectReason::kAccepted); break;  // republished: a no-op
      case MissionVerdict::kOlderEpoch: rejects_.count(RejectReason::kOutOfOrder); break;
      case MissionVerdict::kRefused:
        rejects_.count(RejectReason::kMissionRefused);
        if (!d.mission_refused_warned) {
          spdlog::warn("FormationCommand refused (epoch {} against {}: an epoch reused with other content, or another vessel "
                       "count or duration than the mission's); counted in Telemetry.rejected_mission_refused, warned once",
                       mission.epoch, d.mission.epoch);
          d.mission_refused_warned = true;
        }
        break;
    }
  }
}

void VesselComms::take_sensor_states() {
  Impl& d = *impl_;
  SampleInfo info;
  msg::SensorState sensor;
  while (d.sensor_reader->take_next_sample(&sensor, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    if (d.lockstep && is_asked_again(sensor)) {  // not a new sample: no check, no count
      asked_again_tick_.store(sensor.seq());
      continue;
    }
    const std::int64_t now_ns = rt::monotonic_now_ns();
    const StateFields fields = state_fields(sensor);
    const RejectReason verdict = validate_sensor_sample(fields, d.config.vessel_id, d.sensor_history,
                                                        d.sensor_clock(now_ns), d.config.limits);
    rejects_.count(verdict);
    if (verdict != RejectReason::kAccepted) continue;
    if (d.sensor.mission_running && !sensor.mission_running()) continue;  // a stale pre-mission sample
    d.sensor_history.accept(fields);
    if (fields.running && !d.sensor_anchored) {
      d.sensor_anchored = true;
      d.sensor_anchor_stamp_s = fields.stamp_s;
      d.sensor_anchor_ns = now_ns;
    }
    const bool new_tick = !d.sensor_seen || sensor.seq() != d.sensor.seq || sensor.mission_running() != d.sensor.mission_running;
    d.sensor = SensorSample{true, sensor.mission_running(), sensor.seq(), sensor.stamp_s(), sensor.plant_send_ns(),
                            now_ns, to_pose(sensor.eta()), to_pose(sensor.nu())};
    d.sensor_seen = true;
    sensor_heard_.store(true, std::memory_order_relaxed);
    if (d.nearby.due(d.sensor.eta(0), d.sensor.eta(1))) {
      d.recentre_due = true;
      d.recentre_x_m = d.sensor.eta(0);
      d.recentre_y_m = d.sensor.eta(1);
    }
    if (d.harness != nullptr) d.harness->on_sensor(d.sensor, new_tick);
    if (!d.lockstep) {
      d.sensor.tick = d.sensor.seq;
      d.mailboxes.sensor.write(d.sensor);
      d.mailboxes.sensor_ready.post();
    }
  }
}

// Exactly the running sample of the current tick again: the plant asks for its answer again.
bool VesselComms::is_asked_again(const msg::SensorState& sensor) const {
  const Impl& d = *impl_;
  return d.sensor_seen && d.sensor.mission_running && sensor.mission_running() && sensor.vessel_id() == d.config.vessel_id &&
         sensor.seq() == d.sensor.seq && sensor.stamp_s() == d.sensor.stamp_s && to_pose(sensor.eta()) == d.sensor.eta &&
         to_pose(sensor.nu()) == d.sensor.nu;
}

// True if a neighbour's state changed.
bool VesselComms::take_nav_states() {
  Impl& d = *impl_;
  SampleInfo info;
  msg::NavState nav;
  bool changed = false;
  while (d.nav_reader->take_next_sample(&nav, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    nav_delivered_.fetch_add(1, std::memory_order_relaxed);
    const StateFields fields = state_fields(nav);
    const int vessel_count = d.mission.valid ? d.mission.vessel_count : 0;
    const bool known = fields.vessel_id >= 1 && fields.vessel_id <= kMaxVessels;
    StreamHistory& last = d.nav_history[known ? static_cast<std::size_t>(fields.vessel_id) : 0];
    const RejectReason verdict = validate_nav_sample(fields, d.config.vessel_id, vessel_count, last,
                                                     d.nav_clock(rt::monotonic_now_ns()), d.config.limits);
    rejects_.count(verdict);
    // Lockstep ages samples in mission time (the executive's now is the tick's), real time in wall time.
    const std::int64_t received_ns = d.lockstep ? d.harness->neighbour_arrival_ns(nav.vessel_id(), nav.seq())
                                                : rt::monotonic_now_ns();
    const NeighbourSample sample{nav.vessel_id(), nav.seq(), nav.stamp_s(), received_ns, to_pose(nav.eta()), to_pose(nav.nu())};
    // Lockstep: a NavState delivered after a newer one of its vessel (it passed every check but
    // the order) is still the one its tick needs (harness/lockstep_gate.cpp); it refreshes nothing.
    if (verdict == RejectReason::kOutOfOrder && d.lockstep) d.harness->on_neighbour(sample);
    if (verdict != RejectReason::kAccepted) continue;
    last.accept(fields);  // a repeat never gets here: it refreshes no freshness
    d.neighbours[static_cast<std::size_t>(fields.vessel_id)] = sample;
    if (d.lockstep) d.harness->on_neighbour(sample);
    changed = true;
  }
  return changed;
}

void VesselComms::receive_available(bool on_receive_thread) {
  Impl& d = *impl_;
  d.receive_pending.store(true);
  while (d.receive_pending.load()) {
    std::unique_lock<std::mutex> lock(d.receive_mutex, std::try_to_lock);
    if (!lock.owns_lock()) return;  // the holder sees the note once it is done
    d.receive_pending.store(false);
    take_formation_commands();
    take_sensor_states();
    const bool neighbours_changed = take_nav_states();
    if (d.lockstep) {
      SensorSample sensor;
      NeighbourSnapshot snapshot;
      if (d.harness->release_tick(d.mission, sensor, snapshot)) {
        d.mailboxes.neighbours.write(snapshot);
        d.mailboxes.sensor.write(sensor);
        d.mailboxes.tick_ready.post();
      }
    } else if (neighbours_changed) {
      d.mailboxes.neighbours.write(d.latest_snapshot());
    }
    if (d.recentre_due && on_receive_thread) {
      d.nearby.follow(d.recentre_x_m, d.recentre_y_m);
      d.recentre_due = false;
    } else if (d.recentre_due) {
      d.waitset.wake();  // the receive thread moves the filter
    }
  }
}

void VesselComms::receive_loop(const std::atomic<bool>& keep_running) {
  Impl& d = *impl_;
  while (keep_running.load()) {
    d.waitset.wait(0.01);
    receive_available(true);
  }
  const std::lock_guard<std::mutex> lock(d.receive_mutex);  // a listener may still be at work
  if (d.harness != nullptr) {
    const std::string summary = d.harness->summary();
    if (!summary.empty()) spdlog::info("{}", summary);
    if (d.harness->lockstep_timeouts() > 0) spdlog::info("{} lockstep timeouts", d.harness->lockstep_timeouts());
  }
  if (d.nearby.limited()) {
    spdlog::info("neighbourhood: NavStates of the vessels within {:.1f} m delivered ({} in all), the filter moved {} times",
                 d.config.neighbourhood.filter_radius_m(), nav_delivered_.load(), d.nearby.recentres());
  }
}

void VesselComms::wake() { impl_->waitset.wake(); }

void VesselComms::stop() {
  if (impl_->participant == nullptr) return;
  impl_->waitset.detach_all();
  for (DataReader* reader : {impl_->sensor_reader, impl_->nav_reader, impl_->formation_reader})
    if (reader != nullptr) reader->set_listener(nullptr);
  dds::destroy_participant(impl_->participant);
  impl_->participant = nullptr;
}

}  // namespace flotilla
