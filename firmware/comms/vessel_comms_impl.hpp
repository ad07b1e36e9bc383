// VesselComms's private state (vessel_comms.cpp: participant, endpoints, the receive thread;
// vessel_comms_transmit.cpp: the transmit thread). Included by those two files only.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include "common/dds/reader_waitset.hpp"
#include "firmware/comms/lockstep_answer.hpp"
#include "firmware/comms/nearby_nav_filter.hpp"
#include "firmware/comms/vessel_comms.hpp"

namespace flotilla {

// Lockstep: a sample is taken in the Fast DDS thread that delivered it, without waking the
// receive thread (one wake-up a sample: a fifth of a 4-vessel lockstep fleet's context switches).
struct VesselComms::SampleListener final : eprosima::fastdds::dds::DataReaderListener {
  explicit SampleListener(VesselComms& c) : comms(c) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* /*reader*/) override { comms.receive_available(false); }
  VesselComms& comms;
};

struct VesselComms::Impl {
  using DomainParticipant = eprosima::fastdds::dds::DomainParticipant;
  using DataReader = eprosima::fastdds::dds::DataReader;
  using DataWriter = eprosima::fastdds::dds::DataWriter;
  VesselCommsConfig config;
  VesselHarness* harness;
  VesselMailboxes& mailboxes;
  TransitionRing& transitions;
  DurableWriter* writer;
  bool lockstep;
  DomainParticipant* participant = nullptr;
  DataReader* sensor_reader = nullptr;
  DataReader* nav_reader = nullptr;
  DataReader* formation_reader = nullptr;
  DataWriter* actuator_writer = nullptr;
  DataWriter* nav_writer = nullptr;
  DataWriter* telemetry_writer = nullptr;
  dds::ReaderWaitSet waitset;
  NearbyNavSubscription nearby;  // the NavState reader's neighbourhood filter (receive thread)
  std::optional<SampleListener> listener;  // lockstep

  // receive side: under receive_mutex (the receive thread, and in lockstep the readers' listener)
  std::mutex receive_mutex;
  std::atomic<bool> receive_pending{false};
  bool recentre_due = false;  // the filter's centre should move (nearby.due), to here:
  double recentre_x_m = 0.0;
  double recentre_y_m = 0.0;
  MissionSnapshot mission;
  msg::FormationCommand mission_command;  // the command of `mission`, for its republished repeats
  SensorSample sensor;
  bool sensor_seen = false;
  StreamHistory sensor_history;           // the last accepted own sample that was kept
  bool sensor_anchored = false;           // real time: the own clock's anchor, the first running sample
  double sensor_anchor_stamp_s = 0.0;
  std::int64_t sensor_anchor_ns = 0;
  std::array<std::optional<NeighbourSample>, kMaxVessels + 1> neighbours{};  // the latest, by vessel id
  std::array<StreamHistory, kMaxVessels + 1> nav_history{};                  // by vessel id (0: unknown ids)

  // transmit thread
  msg::ActuatorCommand command;
  msg::NavState nav;
  msg::Telemetry telemetry;
  std::uint64_t command_seq = 0;
  std::uint64_t telemetry_seq = 0;
  RecentTransitions recent;
  std::int64_t next_telemetry_ns = 0;
  double next_telemetry_s = 0.0;  // lockstep, running: mission time
  bool checkpoint_warned = false;
  bool nav_published = false;
  bool mission_refused_warned = false;  // receive side
  LockstepAnswer answer;                // transmit thread: the tick the last command answered

  Impl(const VesselCommsConfig& c, VesselHarness* h, VesselMailboxes& m, TransitionRing& t, DurableWriter* w)
      : config(c), harness(h), mailboxes(m), transitions(t), writer(w), lockstep(c.lockstep) {}

  double mission_duration_s() const { return mission.valid ? mission.duration_s : 0.0; }

  // The clock own SensorStates are judged by: real time, the anchor's mission time plus the wall
  // time since (the plant never runs ahead of the wall clock; it pauses on a stall); lockstep,
  // the last accepted running sample's (the plant's tick is the clock).
  ReceiverClock sensor_clock(std::int64_t now_ns) const {
    double now_s = -1.0;
    if (lockstep && sensor_history.seen && sensor_history.running) now_s = sensor_history.stamp_s;
    if (!lockstep && sensor_anchored) now_s = sensor_anchor_stamp_s + static_cast<double>(now_ns - sensor_anchor_ns) * 1e-9;
    return ReceiverClock{now_s, mission_duration_s()};
  }

  // The clock neighbours' NavStates are judged by: our latest own stamp, in real time plus the
  // wall time since it arrived (an own sensor dropout does not stop our clock).
  ReceiverClock nav_clock(std::int64_t now_ns) const {
    if (!sensor_seen) return ReceiverClock{-1.0, mission_duration_s()};
    const double since_s = lockstep ? 0.0 : static_cast<double>(std::max<std::int64_t>(now_ns - sensor.received_ns, 0)) * 1e-9;
    return ReceiverClock{sensor.stamp_s + since_s, mission_duration_s()};
  }

  NeighbourSnapshot latest_snapshot() const {
    NeighbourSnapshot snapshot;
    for (int id = 1; id <= kMaxVessels && snapshot.count < kMaxNeighbours; ++id) {
      if (neighbours[static_cast<std::size_t>(id)]) snapshot.entries[static_cast<std::size_t>(snapshot.count++)] = *neighbours[static_cast<std::size_t>(id)];
    }
    return snapshot;
  }
};

}  // namespace flotilla
