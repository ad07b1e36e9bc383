// flotilla-fleet-constants: prints the fleet's capacities and network numbering
// (common/fleet_capacity.hpp) as one JSON object, so that the Python side reads them from the
// same definition as the C++ side (build/bin/fleet_constants.json, tools/launcher/fleet_constants.py).
// Usage: flotilla-fleet-constants [OUT.json]   (stdout without an argument)
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "common/dds/topic_names.hpp"
#include "common/fleet_capacity.hpp"

namespace {

std::string constants_json() {
  using namespace flotilla;
  std::ostringstream o;
  o << "{\n"
    << "  \"max_vessels\": " << kMaxVessels << ",\n"
    << "  \"max_neighbours\": " << kMaxNeighbours << ",\n"
    << "  \"max_formation_phases\": " << kMaxFormationPhases << ",\n"
    << "  \"plant_participant_id\": " << kPlantParticipantId << ",\n"
    << "  \"gateway_participant_id\": " << kGatewayParticipantId << ",\n"
    << "  \"gateway_rejoin_participant_id\": " << kGatewayRejoinParticipantId << ",\n"
    << "  \"vessel_participant_id_offset\": " << vessel_participant_id(0) << ",\n"
    << "  \"first_tool_participant_id\": " << kFirstToolParticipantId << ",\n"
    << "  \"max_participants\": " << kMaxParticipants << ",\n"
    << "  \"max_domain_id\": " << kMaxDomainId << ",\n"
    << "  \"port_base\": " << kPortBase << ",\n"
    << "  \"domain_id_gain\": " << kDomainIdGain << ",\n"
    << "  \"participant_id_gain\": " << kParticipantIdGain << ",\n"
    << "  \"discovery_unicast_offset\": " << kDiscoveryUnicastOffset << ",\n"
    << "  \"user_unicast_offset\": " << kUserUnicastOffset << ",\n"
    << "  \"discovery_server_count\": " << kDiscoveryServerCount << ",\n"
    << "  \"discovery_server_port_offset\": " << kDiscoveryServerPortOffset << ",\n"
    << "  \"shm_data_port_base\": " << kShmDataPortBase << ",\n"
    << "  \"shm_data_ports_per_process\": " << kShmDataPortsPerProcess << ",\n"
    << "  \"loopback_address\": \"" << kLoopbackAddress << "\",\n"
    << "  \"namespace_octet0\": " << kNamespaceOctet0 << ",\n"
    << "  \"namespace_octet1\": " << kNamespaceOctet1 << ",\n"
    << "  \"namespace_host_offset\": " << kNamespaceHostOffset << ",\n"
    << "  \"namespace_prefix_length\": " << kNamespacePrefixLength << ",\n"
    << "  \"namespace_output_port_offset\": " << kNamespaceOutputPortOffset << ",\n"
    << "  \"topics\": {\"sensor_prefix\": \"" << dds::kSensorTopicPrefix << "\", \"actuator_prefix\": \""
    << dds::kActuatorTopicPrefix << "\", \"nav\": \"" << dds::kNavTopic << "\", \"formation\": \"" << dds::kFormationTopic
    << "\", \"telemetry\": \"" << dds::kTelemetryTopic << "\", \"truth\": \"" << dds::kTruthTopic << "\", \"truth_replay_request\": \""
    << dds::kTruthReplayRequestTopic << "\", \"truth_replay\": \"" << dds::kTruthReplayTopic << "\", \"ping\": \""
    << dds::kPingTopic << "\", \"pong\": \"" << dds::kPongTopic << "\"},\n"
    << "  \"partitions\": {\"vessel_prefix\": \"" << dds::kVesselPartitionPrefix << "\", \"any_vessel\": \""
    << dds::kAnyVesselPartition << "\", \"plant\": \"" << dds::kPlantPartition << "\", \"gateway\": \""
    << dds::kGatewayPartition << "\", \"ping\": \"" << dds::kPingPartition << "\", \"pong\": \"" << dds::kPongPartition
    << "\"}\n"
    << "}\n";
  return o.str();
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
