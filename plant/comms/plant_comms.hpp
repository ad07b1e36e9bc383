// The plant's DDS side: one loopback participant (id kPlantParticipantId) with, per vessel i,
//   writer  SensorState      flotilla/sensor/vessel_<i>    partition "plant"     state QoS (best effort / lockstep reliable)
//   reader  ActuatorCommand  flotilla/actuator/vessel_<i>  partition "vessel_*"  state QoS
// and for the fleet
//   writer  PlantTruth          flotilla/truth                 partition "plant"    reliable, keep last 256
//   writer  PlantTruth          flotilla/truth_replay          partition "plant"    reliable, keep last 256
//   reader  TruthReplayRequest  flotilla/truth_replay_request  partition "gateway"  reliable, keep last 8
//   reader  FormationCommand    flotilla/formation             partition "gateway"  reliable, transient local, keep last 1
// and a WaitSet over the readers. Commands come out validated and converted (ReceivedCommand);
// samples go in from the plant's own types. Network faults of the run (not in network namespaces,
// where nftables applies them; not in lockstep, where the receivers apply them at simulated time):
// the participant sends through the fault-injecting transport (harness/fault_transport.hpp), and
// apply_network_faults() sets the plant's outgoing links at mission time.
// One thread (the plant's loop) calls everything; in real time the truth is written by a thread
// of its own (truth_publisher.hpp), which also keeps it in a TruthHistory of
// dds::truth_history_depth ticks, and a rejoining gateway's requests for the ticks it missed are
// served from there by another (truth_replay_server.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/reader_waitset.hpp"
#include "flotilla.h"
#include "harness/fault_table.hpp"
#include "harness/fault_timeline.hpp"
#include "harness/network_fault_schedule.hpp"
#include "plant/comms/truth_history.hpp"
#include "plant/comms/truth_publisher.hpp"
#include "plant/comms/truth_replay_server.hpp"
#include "plant/simulation/command_screen.hpp"
#include "plant/simulation/fleet_plant.hpp"
#include "plant/simulation/plant_config.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class DataWriter;
class DataReader;
class Publisher;
class Subscriber;
}  // namespace eprosima::fastdds::dds

namespace flotilla::plant {

enum class MissionState : std::uint8_t { kWaiting, kRunning, kStopped };

// An ActuatorCommand as taken: `verdict` kAccepted if it has its vessel's id and finite thrust
// (kBadId, kNonFinite otherwise: count it, do not apply it).
struct ReceivedCommand {
  RejectReason verdict = RejectReason::kAccepted;
  long long sensor_seq = 0;      // the SensorState sequence it answers (-1: beyond a long long)
  Vector3 tau_n = Vector3::Zero();
  bool vessel_waiting = false;   // sent by a vessel still waiting for the mission
  std::int64_t reception_ns = 0; // DDS reception timestamp (CLOCK_REALTIME)
};

// One SensorState as the plant sends it.
struct SensorSample {
  std::uint64_t seq = 0;        // the control tick (0 before the mission)
  double stamp_s = 0.0;         // mission time (0 before the mission)
  bool mission_running = false;
  std::int64_t send_ns = 0;     // CLOCK_MONOTONIC, for the vessel's phase lock
  VesselState measured;
};

// Validation: `sample` is a command of vessel `vessel_id` with finite thrust.
bool valid_command(const msg::ActuatorCommand& sample, std::int32_t vessel_id);
RejectReason command_verdict(const msg::ActuatorCommand& sample, std::int32_t vessel_id);
ReceivedCommand to_received_command(const msg::ActuatorCommand& sample, std::int64_t reception_ns);
msg::SensorState to_sensor_state(std::int32_t vessel_id, const SensorSample& sample);
msg::PlantTruth to_plant_truth(const PlantVessel& vessel, std::uint64_t seq, double stamp_s);

class PlantComms {
 public:
  // nullptr with the reason in `error` if the participant or an entity could not be made.
  static std::unique_ptr<PlantComms> create(const PlantConfig& config, std::string& error);
  ~PlantComms();
  PlantComms(const PlantComms&) = delete;
  PlantComms& operator=(const PlantComms&) = delete;

  // Vessel `index` (in the slice's order).
  void write_sensor(std::size_t index, const SensorSample& sample);
  // What Fast DDS says of vessel `index`'s two links, for the log of a tick asked again: whether
  // its reader acknowledged every SensorState, and its command reader's matched writers and
  // samples lost or rejected.
  std::string link_status(std::size_t index);
  // Vessel `index`'s truth; with PlantTruth.commands_heard: a valid command of it taken before.
  // `running`: a tick of the mission (lockstep waits for the gateway's acknowledgement), not a waiting repeat.
  void write_truth(std::size_t index, const PlantVessel& vessel, std::uint64_t seq, double stamp_s, bool running);
  // The next command of vessel `index` (its verdict in out.verdict); false when none is left.
  // Invalid ones are also counted in rejected(); a valid one (a waiting vessel's too) marks the
  // vessel heard.
  bool take_command(std::size_t index, ReceivedCommand& out);
  // The mission state of the FormationCommand in force: a new one needs a higher epoch, the same
  // epoch again is a no-op if identical (the gateway republishes it) and refused otherwise, and
  // one with another vessel count or duration than the mission's is refused
  // (judge_formation_command); refusals are counted by cause and logged the first time.
  MissionState take_mission_state();
  // FormationCommands refused, by cause (kOutOfOrder: a lower epoch; kMissionRefused).
  const RejectTally& formation_rejects() const { return formation_rejects_; }
  // Blocks until a reader has unread samples or timeout_s passed.
  void wait(double timeout_s) { waitset_.wait(timeout_s); }
  // Real time with network faults: the plant's outgoing links at mission time t_s (else nothing).
  void apply_network_faults(double t_s);

  std::uint64_t rejected() const { return rejected_; }
  // Ends the truth thread, detaches the waits, destroys the participant; idempotent.
  void shutdown();

 private:
  PlantComms(const PlantConfig& config);
  bool make_entities(std::string& error);
  bool make_vessel_endpoints(std::int32_t vessel_id, std::string& error);

  bool lockstep_;
  double lockstep_timeout_s_;  // the longest a lockstep truth sample waits for the gateway's acknowledgement
  double control_rate_hz_;
  std::vector<std::int32_t> vessel_ids_;
  std::vector<bool> commands_heard_;  // per vessel: a valid ActuatorCommand taken since start
  FaultTimeline faults_;  // the slice's (the schedule refers to this copy)
  std::shared_ptr<dds::faults::FaultTable> fault_table_;
  std::unique_ptr<NetworkFaultSchedule> fault_schedule_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* vessel_subscriber_ = nullptr;
  eprosima::fastdds::dds::Subscriber* gateway_subscriber_ = nullptr;
  std::vector<eprosima::fastdds::dds::DataWriter*> sensor_writers_;
  std::vector<eprosima::fastdds::dds::DataReader*> actuator_readers_;
  eprosima::fastdds::dds::DataWriter* truth_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* formation_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* replay_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* replay_request_reader_ = nullptr;
  std::unique_ptr<TruthHistory<msg::PlantTruth>> truth_history_;
  std::unique_ptr<TruthPublisher> truth_publisher_;  // writes truth_writer_ (off the loop in real time)
  std::unique_ptr<TruthReplayServer> replay_server_;
  dds::ReaderWaitSet waitset_;
  bool have_mission_ = false;
  msg::FormationCommand mission_command_;  // the one in force
  RejectTally formation_rejects_;
  MissionState mission_state_ = MissionState::kWaiting;
  std::uint64_t rejected_ = 0;
};

}  // namespace flotilla::plant
