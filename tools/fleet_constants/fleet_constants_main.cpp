// flotilla-fleet-constants: prints the fleet's capacities and network numbering
// (common/fleet_capacity.hpp) as one JSON object, so that the Python side reads them from the
// same definition as the C++ side (build/bin/fleet_constants.json, tools/launcher/fleet_constants.py).
// Usage: flotilla-fleet-constants [OUT.json]   (stdout without an argument)
#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "common/dds/topic_names.hpp"
#include "common/fleet_capacity.hpp"

namespace {

std::string constants_json() {
  using namespace flotilla;
  const nlohmann::ordered_json constants = {
      {"max_vessels", kMaxVessels},
      {"max_neighbours", kMaxNeighbours},
      {"max_formation_phases", kMaxFormationPhases},
      {"plant_participant_id", kPlantParticipantId},
      {"gateway_participant_id", kGatewayParticipantId},
      {"gateway_rejoin_participant_id", kGatewayRejoinParticipantId},
      {"vessel_participant_id_offset", vessel_participant_id(0)},
      {"first_tool_participant_id", kFirstToolParticipantId},
      {"max_participants", kMaxParticipants},
      {"max_domain_id", kMaxDomainId},
      {"port_base", kPortBase},
      {"domain_id_gain", kDomainIdGain},
      {"participant_id_gain", kParticipantIdGain},
      {"discovery_unicast_offset", kDiscoveryUnicastOffset},
      {"user_unicast_offset", kUserUnicastOffset},
      {"discovery_server_count", kDiscoveryServerCount},
      {"discovery_server_port_offset", kDiscoveryServerPortOffset},
      {"shm_data_port_base", kShmDataPortBase},
      {"shm_data_ports_per_process", kShmDataPortsPerProcess},
      {"loopback_address", kLoopbackAddress},
      {"namespace_octet0", kNamespaceOctet0},
      {"namespace_octet1", kNamespaceOctet1},
      {"namespace_host_offset", kNamespaceHostOffset},
      {"namespace_prefix_length", kNamespacePrefixLength},
      {"namespace_output_port_offset", kNamespaceOutputPortOffset},
      {"topics", {{"sensor_prefix", dds::kSensorTopicPrefix}, {"actuator_prefix", dds::kActuatorTopicPrefix},
                  {"nav", dds::kNavTopic}, {"formation", dds::kFormationTopic}, {"telemetry", dds::kTelemetryTopic},
                  {"truth", dds::kTruthTopic}, {"truth_replay_request", dds::kTruthReplayRequestTopic},
                  {"truth_replay", dds::kTruthReplayTopic}, {"ping", dds::kPingTopic}, {"pong", dds::kPongTopic}}},
      {"partitions", {{"vessel_prefix", dds::kVesselPartitionPrefix}, {"any_vessel", dds::kAnyVesselPartition},
                      {"plant", dds::kPlantPartition}, {"gateway", dds::kGatewayPartition},
                      {"ping", dds::kPingPartition}, {"pong", dds::kPongPartition}}}};
  return constants.dump(2) + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2) {
    std::cerr << "usage: flotilla-fleet-constants [OUT.json]\n";
    return 2;
  }
  const std::string text = constants_json();
  if (argc == 1) {
    std::cout << text;
    return std::cout.good() ? 0 : 1;
  }
  const std::string path = argv[1];
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    if (!out.good()) {
      std::cerr << "flotilla-fleet-constants: cannot write " << tmp << "\n";
      return 1;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::cerr << "flotilla-fleet-constants: cannot rename " << tmp << " to " << path << "\n";
    return 1;
  }
  return 0;
}
