#include "firmware/comms/vessel_comms.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "harness/lockstep_link_faults.hpp"
#include "harness/network_fault_schedule.hpp"
#include "firmware/comms/checkpoint.hpp"
#include "common/dds/participant.hpp"
#include "harness/fault_transport.hpp"
#include "common/dds/reader_waitset.hpp"
#include "common/dds/topics.hpp"
#include "flotillaPubSubTypes.h"

namespace flotilla {

using namespace eprosima::fastdds::dds;

void RejectCounters::count(RejectReason reason) noexcept {
  switch (reason) {
    case RejectReason::kAccepted: accepted.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kNonFinite: non_finite.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kBadId: bad_id.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kBadStamp: bad_stamp.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kImpossible: impossible.fetch_add(1, std::memory_order_relaxed); break;
    case RejectReason::kOutOfOrder: out_of_order.fetch_add(1, std::memory_order_relaxed); break;
  }
}

namespace {

template <typename Msg>
StateFields state_fields(const Msg& m) {
  StateFields f;
  f.vessel_id = m.vessel_id();
  f.seq = m.seq();
  f.stamp_s = m.stamp_s();
  f.eta = m.eta();
  f.nu = m.nu();
  return f;
}

Pose to_pose(const std::array<double, 3>& a) { return Pose(a[0], a[1], a[2]); }

// A FormationCommand as the mission the control law uses; false if it is malformed.
bool to_mission(const msg::FormationCommand& c, std::int32_t own_id, MissionSnapshot& out) {
  if (c.vessel_count() < 1 || c.vessel_count() > kMaxVessels || own_id > c.vessel_count()) return false;
  if (c.phase_count() < 1 || c.phase_count() > kMaxFormationPhases || c.reference_kind() > 2) return false;
  if (c.mission_state() > msg::kMissionStopped) return false;
  MissionSnapshot m;
  m.valid = true;
  m.epoch = c.epoch();
  m.state = c.mission_state();
  m.vessel_count = c.vessel_count();
  m.duration_s = c.duration_s();
  m.reference.kind = static_cast<ReferenceKind>(c.reference_kind());
  m.reference.origin_m = Vector2(c.reference_origin_m()[0], c.reference_origin_m()[1]);
  m.reference.speed_mps = c.reference_speed_mps();
  m.reference.amplitude_m = c.reference_amplitude_m();
  m.reference.angular_frequency_radps = c.reference_angular_frequency_radps();
  m.reference.course_rad = c.reference_course_rad();
  m.reference.radius_m = c.reference_radius_m();
  m.formation.vessel_count = m.vessel_count;
  m.formation.phase_count = c.phase_count();
  bool finite = std::isfinite(m.duration_s) && m.reference.origin_m.allFinite() && std::isfinite(m.reference.speed_mps) &&
                std::isfinite(m.reference.amplitude_m) && std::isfinite(m.reference.angular_frequency_radps) &&
                std::isfinite(m.reference.course_rad) && std::isfinite(m.reference.radius_m);
  for (int k = 0; k < m.formation.phase_count; ++k) {
    const msg::FormationPhase& phase = c.phases()[static_cast<std::size_t>(k)];
    FormationPhase& target = m.formation.phases[static_cast<std::size_t>(k)];
    target.effective_from_s = phase.effective_from_s();
    finite = finite && std::isfinite(target.effective_from_s);
    for (int i = 0; i < m.vessel_count; ++i) {
      const auto& l = phase.offsets_m()[static_cast<std::size_t>(i)];
      target.offsets_m[static_cast<std::size_t>(i)] = Vector2(l[0], l[1]);
      finite = finite && std::isfinite(l[0]) && std::isfinite(l[1]);
    }
  }
  if (!finite) return false;
  out = m;
  return true;
}

// The last NavStates of one neighbour, by sequence (lockstep needs the one of tick k-1, and with
// network faults the newest one visible at tick k: delays up to kDepth - 2 ticks).
struct NeighbourHistory {
  static constexpr int kDepth = 64;
  std::array<NeighbourSample, kDepth> samples{};
  int count = 0;
  std::uint64_t last_seq = 0;
  bool seen = false;
  void add(const NeighbourSample& s) {
    samples[static_cast<std::size_t>(count % kDepth)] = s;
    ++count;
    last_seq = s.seq;
    seen = true;
  }
  const NeighbourSample* latest() const {
    return count == 0 ? nullptr : &samples[static_cast<std::size_t>((count - 1) % kDepth)];
  }
  const NeighbourSample* find(std::uint64_t seq) const {
    for (int k = 0; k < std::min(count, kDepth); ++k) {
      if (samples[static_cast<std::size_t>(k)].seq == seq) return &samples[static_cast<std::size_t>(k)];
    }
    return nullptr;
  }
};

}  // namespace

struct VesselComms::Impl {
  const ProcessOptions& options;
  std::int32_t vessel_id;
  VesselMailboxes& mailboxes;
  TransitionRing& transitions;
  bool lockstep;
  ValidationLimits limits;
  DomainParticipant* participant = nullptr;
  Publisher* publisher = nullptr;
  Subscriber* plant_subscriber = nullptr;
  Subscriber* vessel_subscriber = nullptr;
  Subscriber* gateway_subscriber = nullptr;
  DataReader* sensor_reader = nullptr;
  DataReader* nav_reader = nullptr;
  DataReader* formation_reader = nullptr;
  DataWriter* actuator_writer = nullptr;
  DataWriter* nav_writer = nullptr;
  DataWriter* telemetry_writer = nullptr;
  dds::ReaderWaitSet waitset;
  // Network faults of the scenario on this vessel's outgoing links (null without any).
  std::shared_ptr<dds::faults::FaultTable> faults;
  std::unique_ptr<NetworkFaultSchedule> fault_schedule;
  // Lockstep: the network faults (and this vessel's sensor dropouts) on its incoming links, at
  // simulated time (null without any); the samples' mission times of use follow from them.
  std::unique_ptr<LockstepLinkFaults> lockstep_faults;
  std::int64_t period_ns = 0;
  std::array<std::optional<NeighbourSample>, kMaxVessels + 1> visible{};  // lockstep: newest usable, by vessel id
  struct OwnSample {
    SensorSample sample;
    std::int64_t arrival_ns = 0;  // mission time it reached this vessel (lockstep_arrival_ns)
  };
  std::array<OwnSample, NeighbourHistory::kDepth> own_history{};  // lockstep, running: the last own samples
  int own_count = 0;
  std::optional<SensorSample> own_visible;  // lockstep: the newest own sample usable so far

  // receive thread state
  MissionSnapshot mission;
  SensorSample sensor;
  bool sensor_seen = false;
  std::array<NeighbourHistory, kMaxVessels + 1> neighbours{};  // by vessel id
  bool tick_pending = false;
  std::int64_t tick_pending_since_ns = 0;

  Impl(const ProcessOptions& o, std::int32_t id, VesselMailboxes& m, TransitionRing& t)
      : options(o), vessel_id(id), mailboxes(m), transitions(t), lockstep(o.clock == ClockMode::kLockstep) {
    limits.control_period_s = control_period_s(o.scenario);
    period_ns = std::llround(limits.control_period_s * 1e9);
  }

  // Lockstep: the mission time (ns) at which a sample of tick `seq` from `source` (an endpoint)
  // reaches this vessel: sent at seq x period, later by the link's delay; never if the link lost
  // it. The plant's SensorState is usable from then on, a neighbour's NavState from the next tick
  // (it is sent after that neighbour's step), as in real time.
  std::int64_t lockstep_arrival_ns(std::int32_t source, std::uint64_t seq) {
    const std::uint64_t late = lockstep_faults ? lockstep_faults->late_ticks(source, seq) : 0;
    if (late == LockstepLinkFaults::kLost) return std::numeric_limits<std::int64_t>::max();
    return static_cast<std::int64_t>(seq + late) * period_ns;
  }

  NeighbourSnapshot latest_snapshot() const {
    NeighbourSnapshot snapshot;
    for (int id = 1; id <= kMaxVessels && snapshot.count < kMaxNeighbours; ++id) {
      const NeighbourSample* s = neighbours[static_cast<std::size_t>(id)].latest();
      if (s != nullptr) snapshot.entries[static_cast<std::size_t>(snapshot.count++)] = *s;
    }
    return snapshot;
  }

  // Lockstep: the tick's inputs are the own SensorState k and each neighbour's NavState
  // max(k - 1, 0). Released when all are in, or after the timeout with those that are. The tick
  // waits for them to arrive (they are never lost on the wire), then the control law gets the
  // newest sample of each it may use at tick k (received_ns: the mission time it reached this
  // vessel, LockstepLinkFaults): without faults exactly those, with faults possibly older ones, or
  // none.
  void try_release_tick(std::atomic<std::uint64_t>& timeouts) {
    if (!tick_pending) return;
    const bool running = sensor.mission_running && mission.valid && mission.state == msg::kMissionRunning;
    NeighbourSnapshot snapshot;
    // The plant's first running sample can come before the gateway's running command (two paths):
    // wait for the command, or the tick would be stepped as waiting and never answered.
    bool complete = !(sensor.mission_running && (!mission.valid || mission.state == msg::kMissionWaiting));
    const std::int64_t tick_ns = static_cast<std::int64_t>(sensor.seq) * period_ns;
    SensorSample own = sensor;  // while waiting: the sample as it came, fresh at its tick
    own.tick = sensor.seq;
    own.received_ns = tick_ns;
    if (!running) {
      snapshot = latest_snapshot();
    } else {
      for (int k = 0; k < std::min(own_count, NeighbourHistory::kDepth); ++k) {
        const OwnSample& candidate = own_history[static_cast<std::size_t>(k)];
        if (candidate.arrival_ns <= tick_ns && (!own_visible || candidate.sample.seq > own_visible->seq)) {
          own_visible = candidate.sample;
          own_visible->received_ns = candidate.arrival_ns;
        }
      }
      if (own_visible) {
        own = *own_visible;
      } else {
        own.received_ns = tick_ns - 10'000'000'000LL;  // nothing usable yet: stale by construction
      }
      own.tick = sensor.seq;
      const std::uint64_t needed = sensor.seq > 0 ? sensor.seq - 1 : 0;
      const std::int64_t needed_ns = static_cast<std::int64_t>(needed) * period_ns;  // NavStates reached by then
      for (int id = 1; id <= mission.vessel_count; ++id) {
        if (id == vessel_id) continue;
        const NeighbourHistory& history = neighbours[static_cast<std::size_t>(id)];
        if (history.find(needed) == nullptr) {
          complete = false;
          continue;
        }
        std::optional<NeighbourSample>& seen = visible[static_cast<std::size_t>(id)];
        for (int k = 0; k < std::min(history.count, NeighbourHistory::kDepth); ++k) {
          const NeighbourSample& candidate = history.samples[static_cast<std::size_t>(k)];
          if (candidate.received_ns <= needed_ns && (!seen || candidate.seq > seen->seq)) seen = candidate;
        }
        if (seen) snapshot.entries[static_cast<std::size_t>(snapshot.count++)] = *seen;
      }
    }
    const std::int64_t waited_ns = rt::monotonic_now_ns() - tick_pending_since_ns;
    if (!complete && waited_ns < std::llround(options.scenario.fleet.lockstep_timeout_ms * 1e6)) return;
    if (!complete) {
      timeouts.fetch_add(1);
      spdlog::warn("tick {}: {} of {} neighbour states{} after the lockstep timeout", sensor.seq, snapshot.count,
                   mission.vessel_count - 1, running ? "" : ", no running mission");
    }
    mailboxes.neighbours.write(snapshot);
    mailboxes.sensor.write(own);
    tick_pending = false;
    mailboxes.tick_ready.post();
  }
};

VesselComms::VesselComms(const ProcessOptions& options, std::int32_t vessel_id, VesselMailboxes& mailboxes,
                         TransitionRing& transitions)
    : impl_(new Impl(options, vessel_id, mailboxes, transitions)) {}

VesselComms::~VesselComms() {
  stop();
  delete impl_;
}

bool VesselComms::start(std::string& error) {
  Impl& d = *impl_;
  const Scenario& s = d.options.scenario;
  dds::ParticipantOptions p;
  p.domain_id = s.fleet.domain_id;
  dds::parse_transport_mode(s.fleet.transport, p.transport);
  p.participant_id = dds::vessel_participant_id(d.vessel_id);
  p.name = "flotilla-vessel-" + std::to_string(d.vessel_id);
  p.network_namespaces = s.fleet.network == "namespaces";
  p.namespace_peers = dds::fleet_participant_ids(s.vessels.size());
  if (d.lockstep && !s.faults.empty()) {  // at simulated time, on what this vessel takes in
    d.lockstep_faults = std::make_unique<LockstepLinkFaults>(s.faults, fault_endpoint_of_vessel(d.vessel_id), s.duration_s,
                                                             s.firmware.control_rate_hz, s.fleet.fault_seed);
    if (has_network_faults(s.faults))
      spdlog::info("network faults in the scenario: applied at simulated time to the samples this vessel takes in (lockstep)");
  } else if (has_network_faults(s.faults) && !p.network_namespaces) {  // namespaces: nftables applies them
    d.faults = std::make_shared<dds::faults::FaultTable>(s.fleet.fault_seed);
    d.fault_schedule = std::make_unique<NetworkFaultSchedule>(s.faults, fault_endpoint_of_vessel(d.vessel_id), s.duration_s);
    if (!dds::faults::enable_fault_injection(p, d.faults, error)) return false;
    spdlog::info("network faults in the scenario: UDP only, through the fault-injecting transport");
  }
  d.participant = dds::make_participant(p, error);
  if (d.participant == nullptr) return false;
  d.publisher = d.participant->create_publisher(dds::publisher_qos(dds::vessel_partition(d.vessel_id)));
  d.plant_subscriber = d.participant->create_subscriber(dds::subscriber_qos(dds::kPlantPartition));
  d.vessel_subscriber = d.participant->create_subscriber(dds::subscriber_qos(dds::kAnyVesselPartition));
  d.gateway_subscriber = d.participant->create_subscriber(dds::subscriber_qos(dds::kGatewayPartition));
  Topic* sensor = dds::make_topic<msg::SensorStatePubSubType>(d.participant, dds::sensor_topic_name(d.vessel_id));
  Topic* actuator = dds::make_topic<msg::ActuatorCommandPubSubType>(d.participant, dds::actuator_topic_name(d.vessel_id));
  Topic* nav = dds::make_topic<msg::NavStatePubSubType>(d.participant, dds::kNavTopic);
  Topic* formation = dds::make_topic<msg::FormationCommandPubSubType>(d.participant, dds::kFormationTopic);
  Topic* telemetry = dds::make_topic<msg::TelemetryPubSubType>(d.participant, dds::kTelemetryTopic);
  if (!sensor || !actuator || !nav || !formation || !telemetry) {
    error = "cannot create the vessel's topics";
    return false;
  }
  d.sensor_reader = d.plant_subscriber->create_datareader(sensor, dds::state_reader_qos(d.lockstep));
  d.nav_reader = d.vessel_subscriber->create_datareader(nav, dds::state_reader_qos(d.lockstep));
  d.formation_reader = d.gateway_subscriber->create_datareader(formation, dds::formation_reader_qos());
  d.actuator_writer = d.publisher->create_datawriter(actuator, dds::state_writer_qos(d.lockstep));
  d.nav_writer = d.publisher->create_datawriter(nav, dds::state_writer_qos(d.lockstep));
  d.telemetry_writer = d.publisher->create_datawriter(telemetry, dds::record_writer_qos(64));
  if (!d.sensor_reader || !d.nav_reader || !d.formation_reader || !d.actuator_writer || !d.nav_writer ||
      !d.telemetry_writer) {
    error = "cannot create the vessel's readers and writers";
    return false;
  }
  d.waitset.add(d.sensor_reader);
  d.waitset.add(d.nav_reader);
  d.waitset.add(d.formation_reader);
  return true;
}

void VesselComms::receive_loop(const std::atomic<bool>& keep_running) {
  Impl& d = *impl_;
  SampleInfo info;
  msg::FormationCommand formation;
  msg::SensorState sensor;
  msg::NavState nav;
  while (keep_running.load()) {
    d.waitset.wait(0.01);
    while (d.formation_reader->take_next_sample(&formation, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      MissionSnapshot mission;
      if (!to_mission(formation, d.vessel_id, mission)) {
        rejects_.count(RejectReason::kImpossible);
      } else if (!d.mission.valid || mission.epoch >= d.mission.epoch) {
        d.mission = mission;
        d.mailboxes.mission.write(mission);
        rejects_.count(RejectReason::kAccepted);
      } else {
        rejects_.count(RejectReason::kOutOfOrder);
      }
    }
    while (d.sensor_reader->take_next_sample(&sensor, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const StateFields fields = state_fields(sensor);
      const RejectReason verdict = validate_sensor_state(fields, d.vessel_id, d.sensor.mission_running && d.sensor_seen,
                                                         d.sensor.seq, d.limits);
      rejects_.count(verdict);
      if (verdict != RejectReason::kAccepted) continue;
      if (d.sensor.mission_running && !sensor.mission_running()) continue;  // a stale pre-mission sample
      const bool new_tick = !d.sensor_seen || sensor.seq() != d.sensor.seq || sensor.mission_running() != d.sensor.mission_running;
      d.sensor = SensorSample{true, sensor.mission_running(), sensor.seq(), sensor.stamp_s(), sensor.plant_send_ns(),
                              rt::monotonic_now_ns(), to_pose(sensor.eta()), to_pose(sensor.nu())};
      d.sensor_seen = true;
      if (d.fault_schedule && d.sensor.mission_running) d.fault_schedule->apply(d.sensor.stamp_s, *d.faults);
      if (d.lockstep) {
        if (new_tick || !d.tick_pending) d.tick_pending_since_ns = d.sensor.received_ns;  // a repeat keeps the timer
        d.tick_pending = true;
        if (new_tick && d.sensor.mission_running) {
          d.own_history[static_cast<std::size_t>(d.own_count++ % NeighbourHistory::kDepth)] =
              Impl::OwnSample{d.sensor, d.lockstep_arrival_ns(kFaultEndpointPlant, d.sensor.seq)};
        }
      } else {
        d.sensor.tick = d.sensor.seq;
        d.mailboxes.sensor.write(d.sensor);
        d.mailboxes.sensor_ready.post();
      }
    }
    bool neighbours_changed = false;
    const InstanceHandle_t own_writer = d.nav_writer->get_instance_handle();
    while (d.nav_reader->take_next_sample(&nav, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || info.publication_handle == own_writer) continue;  // our own broadcast
      const StateFields fields = state_fields(nav);
      const int vessel_count = d.mission.valid ? d.mission.vessel_count : 0;
      const double own_time_s = d.sensor_seen ? d.sensor.stamp_s : -1.0;
      const std::size_t slot = (fields.vessel_id >= 1 && fields.vessel_id <= kMaxVessels)
                                   ? static_cast<std::size_t>(fields.vessel_id) : 0;
      const RejectReason verdict = validate_nav_state(fields, d.vessel_id, vessel_count, own_time_s,
                                                      d.neighbours[slot].last_seq, d.limits);
      rejects_.count(verdict);
      if (verdict != RejectReason::kAccepted) continue;
      // Lockstep ages samples in mission time (the executive's now is the tick's), real time in wall time.
      const std::int64_t received_ns = d.lockstep ? d.lockstep_arrival_ns(fault_endpoint_of_vessel(nav.vessel_id()), nav.seq())
                                                  : rt::monotonic_now_ns();
      d.neighbours[slot].add(NeighbourSample{nav.vessel_id(), nav.seq(), nav.stamp_s(), received_ns,
                                             to_pose(nav.eta()), to_pose(nav.nu())});
      neighbours_changed = true;
    }
    if (d.lockstep) {
      d.try_release_tick(lockstep_timeouts_);
    } else if (neighbours_changed) {
      d.mailboxes.neighbours.write(d.latest_snapshot());
    }
  }
  if (d.lockstep_faults) {
    spdlog::info("faults on the links into this vessel (lockstep): {} samples lost, {} late",
                 d.lockstep_faults->lost(), d.lockstep_faults->delayed());
  }
}

void VesselComms::set_checkpoint(const std::string& path, double period_s) {
  checkpoint_path_ = path;
  checkpoint_period_s_ = period_s;
}

void VesselComms::transmit_loop(const std::atomic<bool>& keep_running) {
  Impl& d = *impl_;
  double next_checkpoint_s = 0.0;
  bool checkpoint_warned = false;
  const double telemetry_rate_hz = d.options.scenario.fleet.telemetry_rate_hz;
  const std::int64_t telemetry_period_ns = std::llround(1e9 / telemetry_rate_hz);
  std::int64_t next_telemetry_ns = rt::monotonic_now_ns();
  double next_telemetry_s = 0.0;  // lockstep, running: mission time
  StepReport report;
  LoopStats stats;
  std::uint64_t command_seq = 0, telemetry_seq = 0, transitions_total = 0;
  std::array<ModeTransitionEvent, 8> recent{};
  int recent_count = 0;
  msg::ActuatorCommand command;
  msg::NavState nav;
  msg::Telemetry telemetry;
  command.vessel_id(d.vessel_id);
  nav.vessel_id(d.vessel_id);
  telemetry.vessel_id(d.vessel_id);
  while (keep_running.load()) {
    const bool signalled = d.mailboxes.report_ready.wait_for_ns(50'000'000);
    const bool fresh = d.mailboxes.report.read(report);
    if (signalled && fresh) {
      if (report.publish_command) {
        command.seq(++command_seq);
        command.sensor_seq(report.sensor_seq);
        command.sensor_plant_send_ns(report.sensor_plant_send_ns);
        command.stamp_s(report.stamp_s);
        command.tau({report.tau_n(0), report.tau_n(1), report.tau_n(2)});
        command.mode(static_cast<std::uint8_t>(report.mode));
        d.actuator_writer->write(&command);
        if (!d.lockstep && report.sensor_seq > static_cast<std::uint64_t>(d.options.scenario.firmware.realtime.warmup_cycles))
          command_sent_.record_ns(rt::monotonic_now_ns() - report.sensor_plant_send_ns);
      }
      if (!checkpoint_path_.empty() && report.mode != VesselMode::kWaiting && report.stamp_s >= next_checkpoint_s) {
        next_checkpoint_s = report.stamp_s + checkpoint_period_s_;
        std::string error;
        if (!write_checkpoint(checkpoint_path_, VesselCheckpoint{d.vessel_id, report.stamp_s, report.theta_hat}, error) &&
            !checkpoint_warned) {
          spdlog::warn("checkpoint not written: {}", error);
          checkpoint_warned = true;
        }
      }
      nav.seq(report.sensor_seq);
      nav.stamp_s(report.stamp_s);
      nav.eta({report.eta(0), report.eta(1), report.eta(2)});
      nav.nu({report.nu(0), report.nu(1), report.nu(2)});
      nav.mode(static_cast<std::uint8_t>(report.mode));
      d.nav_writer->write(&nav);
    }
    ModeTransitionEvent event;
    while (d.transitions.pop(event)) {
      ++transitions_total;
      if (recent_count == static_cast<int>(recent.size())) {
        std::copy(recent.begin() + 1, recent.end(), recent.begin());
        --recent_count;
      }
      recent[static_cast<std::size_t>(recent_count++)] = event;
      spdlog::info("mode {} -> {} at t = {:.3f} s (reasons 0x{:x})", vessel_mode_name(event.from),
                   vessel_mode_name(event.to), event.stamp_s, event.reasons);
    }
    // Telemetry at fleet.telemetry_rate_hz of wall time; in a running lockstep mission, of mission
    // time (the run is several times faster than real time, and its record repeatable).
    if (d.lockstep && report.mode != VesselMode::kWaiting) {
      if (report.stamp_s < next_telemetry_s) continue;
      next_telemetry_s = (std::floor(report.stamp_s * telemetry_rate_hz + 1e-9) + 1.0) / telemetry_rate_hz;
    } else {
      const std::int64_t now_ns = rt::monotonic_now_ns();
      if (now_ns < next_telemetry_ns) continue;
      next_telemetry_ns += telemetry_period_ns;
      if (next_telemetry_ns < now_ns) next_telemetry_ns = now_ns + telemetry_period_ns;
    }
    d.mailboxes.stats.read(stats);
    telemetry.seq(++telemetry_seq);
    telemetry.stamp_s(report.stamp_s);
    telemetry.mode(static_cast<std::uint8_t>(report.mode));
    telemetry.mode_reasons(report.mode_reasons);
    telemetry.transition_count(static_cast<std::uint32_t>(transitions_total));
    telemetry.recent_transition_count(static_cast<std::uint16_t>(recent_count));
    for (int k = 0; k < recent_count; ++k) {
      msg::ModeTransition& t = telemetry.recent_transitions()[static_cast<std::size_t>(k)];
      t.stamp_s(recent[static_cast<std::size_t>(k)].stamp_s);
      t.from_mode(static_cast<std::uint8_t>(recent[static_cast<std::size_t>(k)].from));
      t.to_mode(static_cast<std::uint8_t>(recent[static_cast<std::size_t>(k)].to));
      t.reason(recent[static_cast<std::size_t>(k)].reasons);
    }
    telemetry.rt_granted(stats.granted);
    telemetry.rt_fifo_priority(stats.fifo_priority);
    telemetry.rt_cpu(stats.cpu);
    telemetry.cycles(stats.cycles);
    telemetry.overruns(stats.overruns);
    telemetry.wakeup_latency_max_us(stats.wakeup_latency_max_us);
    telemetry.compute_mean_us(stats.cycles ? stats.compute_total_us / static_cast<double>(stats.cycles) : 0.0);
    telemetry.compute_max_us(stats.compute_max_us);
    telemetry.neighbour_count(static_cast<std::uint16_t>(report.neighbour_count));
    telemetry.obstacle_count(static_cast<std::uint16_t>(report.obstacle_count));
    const int listed = report.neighbour_count + report.obstacle_count;
    for (int k = 0; k < kMaxNeighbours; ++k) {
      telemetry.neighbour_ids()[static_cast<std::size_t>(k)] = k < listed ? report.neighbour_ids[static_cast<std::size_t>(k)] : 0;
      telemetry.neighbour_age_s()[static_cast<std::size_t>(k)] = k < listed ? report.neighbour_age_s[static_cast<std::size_t>(k)] : 0.0;
    }
    telemetry.rejected_non_finite(rejects_.non_finite.load());
    telemetry.rejected_bad_id(rejects_.bad_id.load());
    telemetry.rejected_bad_stamp(rejects_.bad_stamp.load());
    telemetry.rejected_impossible(rejects_.impossible.load());
    telemetry.rejected_out_of_order(rejects_.out_of_order.load());
    telemetry.accepted_samples(rejects_.accepted.load());
    telemetry.tau({report.tau_n(0), report.tau_n(1), report.tau_n(2)});
    const ControllerDiagnostics& diag = report.diagnostics;
    telemetry.psi({diag.psi(0), diag.psi(1), diag.psi(2)});
    telemetry.sigma({diag.sigma(0), diag.sigma(1), diag.sigma(2)});
    telemetry.potential_sum(diag.potential_sum);
    telemetry.robust_gain(diag.robust_gain);
    telemetry.controller_faults(diag.faults);
    for (int k = 0; k < kParameterCount; ++k) telemetry.theta_hat()[static_cast<std::size_t>(k)] = report.theta_hat(k);
    telemetry.saturated_steps(report.saturated_steps);
    telemetry.reentries(static_cast<std::uint32_t>(report.reentries));
    telemetry.reentry_left_s(diag.reentry_left_s);
    telemetry.adaptation_frozen(diag.adaptation_frozen);
    d.telemetry_writer->write(&telemetry);
    recent_count = 0;
  }
}

void VesselComms::wake() { impl_->waitset.wake(); }

void VesselComms::stop() {
  if (impl_->participant == nullptr) return;
  impl_->waitset.detach_all();
  dds::destroy_participant(impl_->participant);
  impl_->participant = nullptr;
}

}  // namespace flotilla
