// The gateway's DDS side: one loopback participant (id kGatewayParticipantId) with
//   writer  FormationCommand  flotilla/formation  partition "gateway"   reliable, transient local, keep last 1
//   writer  TruthReplayRequest  flotilla/truth_replay_request  partition "gateway"   reliable, keep last 8
//   reader  PlantTruth        flotilla/truth      partition "plant"     reliable, keep last 256
//   reader  PlantTruth        flotilla/truth_replay  partition "plant"  reliable, keep last 256
//   reader  Telemetry         flotilla/telemetry  partition "vessel_*"  reliable, keep last 64
//   reader  NavState          flotilla/nav        partition "vessel_*"  state QoS (best effort / lockstep reliable)
// and a WaitSet over the four readers. Samples leave as the pure records of gateway/recording.
// One thread (the gateway's main loop) calls everything except wake(), which any thread may call.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "harness/fault_transport.hpp"
#include "harness/network_fault_schedule.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/reader_waitset.hpp"
#include "flotilla.h"
#include "gateway/app/gateway_config.hpp"
#include "gateway/comms/mcap_recorder.hpp"
#include "gateway/recording/telemetry_log.hpp"
#include "gateway/recording/truth_assembler.hpp"

namespace eprosima::fastdds::dds {
class DataWriter;
class DataReader;
}  // namespace eprosima::fastdds::dds

namespace flotilla::gateway {

struct NavRecord {
  std::int32_t vessel_id = 0;
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  std::uint8_t mode = 0;
};

struct CommsOptions {
  std::uint32_t domain_id = 0;
  dds::TransportMode transport = dds::TransportMode::kBoth;
  bool lockstep = false;
  // The gateway's faults (GatewayConfig::faults, which must outlive the comms): its network
  // faults, through the fault-injecting transport (not in network namespaces, where nftables
  // applies them, nor in lockstep, where the vessels apply them at simulated time).
  const GatewayFaults* faults = nullptr;
  double duration_s = 0.0;
  bool network_namespaces = false;  // fleet.network namespaces (common/dds/participant.hpp)
  bool discovery_server = false;    // fleet.discovery: server (common/dds/participant.hpp)
  int vessels_per_host = 1;         // fleet.vessels_per_host (common/dds/participant.hpp)
  std::string security_dir;         // DDS Security's key folder (identity "gateway"); empty: off
  std::size_t vessel_count = 0;     // the fleet's, for the namespaces' discovery peers
  std::int32_t participant_id = dds::kGatewayParticipantId;  // or kGatewayRejoinParticipantId
};

VesselTruth to_vessel_truth(const msg::PlantTruth& sample);
TelemetryRecord to_telemetry_record(const msg::Telemetry& sample);
NavRecord to_nav_record(const msg::NavState& sample);

class GatewayComms {
 public:
  // nullptr with the reason in `error` if the participant or an entity could not be made.
  static std::unique_ptr<GatewayComms> create(const CommsOptions& options, std::string& error);
  ~GatewayComms();
  GatewayComms(const GatewayComms&) = delete;
  GatewayComms& operator=(const GatewayComms&) = delete;

  bool publish(const msg::FormationCommand& command);
  // Waits (at most timeout_s) until the readers acknowledged everything written.
  bool wait_for_acknowledgments(double timeout_s);
  int formation_readers_matched() const;

  // Append every unread valid sample.
  void take_truth(std::vector<VesselTruth>& out);
  void take_telemetry(std::vector<TelemetryRecord>& out);
  void take_nav(std::vector<NavRecord>& out);
  // The truth a rejoining gateway missed (plant/comms/truth_replay_server.hpp): ask for ticks
  // first..last, take what the plant sends again. Asking makes sense once the plant's request
  // reader and replay writer are matched (replay_server_matched()).
  bool request_truth_replay(std::uint32_t request_id, std::uint64_t first_seq, std::uint64_t last_seq);
  void take_truth_replay(std::vector<VesselTruth>& out);
  bool replay_server_matched() const;
  // What DDS reports of the replay reader: samples lost (never to come) and rejected (no room).
  std::string replay_reader_losses() const;

  // From now on every sample taken or FormationCommand published is also recorded there
  // (nullptr: none); the recorder must outlive the comms or be unset first.
  void set_recorder(McapRecorder* recorder) { recorder_ = recorder; }

  void wait(double timeout_s) { waitset_.wait(timeout_s); }
  void wake() { waitset_.wake(); }

  // Detaches the wait conditions and destroys the participant; idempotent, also run by the destructor.
  void shutdown();

 private:
  GatewayComms() = default;

  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::DataWriter* formation_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* replay_request_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* truth_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* replay_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* telemetry_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* nav_reader_ = nullptr;
  dds::ReaderWaitSet waitset_;
  McapRecorder* recorder_ = nullptr;
  std::shared_ptr<dds::faults::FaultTable> faults_;   // the scenario's network faults, if any
  std::unique_ptr<NetworkFaultSchedule> fault_schedule_;  // applied at the mission time of the truth taken
};

}  // namespace flotilla::gateway
