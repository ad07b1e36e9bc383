// The fleet's capacities and network numbering, defined once. Pure constexpr, no dependency but
// <cstdint>, so the pure libraries (model/, firmware/control) may include it as well as the DDS
// layer, the plant, the gateway and the tools. Checked against the IDL's array sizes at compile
// time (common/dds/idl_capacity_checks.cpp) and exported to the Python side as JSON
// (tools/fleet_constants/, build/bin/fleet_constants.json, tools/launcher/fleet_constants.py).
#pragma once

#include <cstdint>

namespace flotilla {

// ---- Capacities --------------------------------------------------------------------------
inline constexpr int kMaxVessels = 64;                  // vessel ids 1..kMaxVessels
inline constexpr int kMaxNeighbours = kMaxVessels - 1;  // a vessel's neighbour table
inline constexpr int kMaxFormationPhases = 4;           // the initial formation + 3 changes

// ---- DDS participant ids (fixed per role, so discovery peers are known and ports never race)
inline constexpr std::int32_t kPlantParticipantId = 0;
inline constexpr std::int32_t kGatewayParticipantId = 1;
inline constexpr std::int32_t vessel_participant_id(std::int32_t vessel_id) { return 1 + vessel_id; }
// A gateway restarted with --rejoin takes the other of its two ids from the one it replaces: the
// dead one's shared-memory ports are still open in its peers, and a new port of the same number
// raced their clean-up (the plant sometimes removed the new gateway's port as the dead one's and
// sent it nothing more). Data ports are now every process start's own (shm_data_port, below);
// the other id still keeps its discovery ports apart from the dead one's (with transport shm).
inline constexpr std::int32_t kGatewayRejoinParticipantId = 2 + kMaxVessels;
inline constexpr std::int32_t kFirstToolParticipantId = kGatewayRejoinParticipantId + 1;  // test and diagnostic tools
inline constexpr std::uint32_t kMaxParticipants = kFirstToolParticipantId + 8;  // ids 0..kMaxParticipants-1

// ---- DDS domain and ports (Fast DDS's default port mapping, RTPS 2.x section 9.6.1.1) -----
inline constexpr std::uint32_t kMaxDomainId = 231;  // the last domain whose participants' ports fit in 16 bits
inline constexpr std::uint32_t kPortBase = 7400;               // PB
inline constexpr std::uint32_t kDomainIdGain = 250;            // DG: each domain owns 250 ports
inline constexpr std::uint32_t kParticipantIdGain = 2;         // PG
inline constexpr std::uint32_t kDiscoveryUnicastOffset = 10;   // d1 (metatraffic unicast)
inline constexpr std::uint32_t kUserUnicastOffset = 11;        // d3 (user data unicast)

// The well-known discovery (metatraffic unicast) port of a participant.
inline constexpr std::uint32_t discovery_port(std::uint32_t domain_id, std::uint32_t participant_id) {
  return kPortBase + kDomainIdGain * domain_id + kDiscoveryUnicastOffset + kParticipantIdGain * participant_id;
}
// The first port of a domain's range [first, first + kDomainIdGain).
inline constexpr std::uint32_t domain_first_port(std::uint32_t domain_id) { return kPortBase + kDomainIdGain * domain_id; }
// fleet.discovery: server (tools/launcher/discovery.py): the launcher starts kDiscoveryServerCount
// Fast DDS discovery servers (fast-discovery-server, `fastdds discovery`'s program) per fleet, on
// 127.0.0.1, server k with the GUID prefix of `fastdds discovery -i k`. Server k listens for
// discovery on discovery_server_port(domain, k) and keeps the next port for its own data; both
// lie in the domain's range, above every participant's ports.
inline constexpr std::uint32_t kDiscoveryServerCount = 2;  // the primary and its backup
inline constexpr std::uint32_t kDiscoveryServerPortOffset = 240;
inline constexpr std::uint32_t discovery_server_port(std::uint32_t domain_id, std::uint32_t server) {
  return domain_first_port(domain_id) + kDiscoveryServerPortOffset + 2 * server;
}

// Network namespaces: a participant's UDP output sockets are bound to this port of the domain's
// range, so that the hosts' nftables rules know the sender by (address, port) when several
// processes share a host (tools/netns/).
inline constexpr std::uint32_t kNamespaceOutputPortOffset = 160;
inline constexpr std::uint32_t namespace_output_port(std::uint32_t domain_id, std::uint32_t participant_id) {
  return domain_first_port(domain_id) + kNamespaceOutputPortOffset + participant_id;
}

// Shared memory: the port of a participant's user data (its SHM locator, learnt by its peers in
// discovery) is its process's own, not the well-known port of its participant id: process pid's
// k-th participant takes shm_data_port(pid, k). A process restarted after a SIGKILL (a killed
// plant or vessel) that took its predecessor's port number made a new segment of the same name,
// and a peer that still had the dead one's segment open could go on writing into that for good
// (Fast DDS 2.9.1 re-opens a port only once it is marked unhealthy; one it re-created itself, with
// no listener, never is): 1 run of 14 here, and one CI run, had a restarted plant hear nothing
// from one vessel. Above 16 bits, so no well-known port is ever one of these.
inline constexpr std::uint32_t kShmDataPortBase = 1u << 16;
inline constexpr std::uint32_t kShmDataPortsPerProcess = 16;  // participants a process creates (more wrap around)
inline constexpr std::uint32_t kMaxProcessId = 1u << 22;      // Linux's PID_MAX_LIMIT
inline constexpr std::uint32_t shm_data_port(std::uint32_t pid, std::uint32_t k) {
  return kShmDataPortBase + pid * kShmDataPortsPerProcess + k % kShmDataPortsPerProcess;
}

// ---- Addresses ------------------------------------------------------------------------------
inline constexpr const char* kLoopbackAddress = "127.0.0.1";
// Network namespaces (tools/netns/): participant p of domain D is the host
// kNamespaceOctet0.kNamespaceOctet1.D.(kNamespaceHostOffset + p) on a /kNamespacePrefixLength subnet.
inline constexpr std::uint32_t kNamespaceOctet0 = 10;
inline constexpr std::uint32_t kNamespaceOctet1 = 231;
inline constexpr std::uint32_t kNamespaceHostOffset = 10;
inline constexpr std::uint32_t kNamespacePrefixLength = 24;
// With fleet.vessels_per_host n > 1, vessels share hosts by id (1..n, n+1..2n, ...) and a host
// has the address of its first vessel's participant id; the plant, the gateway and the tools keep
// hosts of their own.
inline constexpr std::int32_t namespace_host_participant_id(std::int32_t participant_id, std::int32_t vessels_per_host) {
  if (vessels_per_host <= 1 || participant_id < vessel_participant_id(1) || participant_id > vessel_participant_id(kMaxVessels)) {
    return participant_id;
  }
  const std::int32_t vessel_id = participant_id - vessel_participant_id(0);
  return vessel_participant_id((vessel_id - 1) / vessels_per_host * vessels_per_host + 1);
}

// ---- Consistency ------------------------------------------------------------------------------
static_assert(kMaxNeighbours >= 1 && kMaxFormationPhases >= 1);
static_assert(vessel_participant_id(1) > kGatewayParticipantId && kGatewayParticipantId > kPlantParticipantId);
static_assert(vessel_participant_id(kMaxVessels) < kGatewayRejoinParticipantId, "vessel ids run into the gateway's");
static_assert(kFirstToolParticipantId < static_cast<std::int32_t>(kMaxParticipants));
static_assert(kUserUnicastOffset + kParticipantIdGain * (kMaxParticipants - 1) < kDomainIdGain,
              "a domain's ports overflow into the next domain's");
static_assert(domain_first_port(kMaxDomainId) + kUserUnicastOffset + kParticipantIdGain * (kMaxParticipants - 1) <= 65535u,
              "ports beyond 16 bits");
static_assert(kUserUnicastOffset + kParticipantIdGain * (kMaxParticipants - 1) < kNamespaceOutputPortOffset &&
                  kNamespaceOutputPortOffset + kMaxParticipants <= kDiscoveryServerPortOffset,
              "the namespaces' output ports overlap a participant's or the discovery servers'");
static_assert(kDiscoveryServerPortOffset + 2 * kDiscoveryServerCount <= kDomainIdGain,
              "the discovery servers' ports overflow into the next domain's");
static_assert(kMaxProcessId <= (0xFFFFFFFFu - kShmDataPortBase) / kShmDataPortsPerProcess,
              "shared-memory data ports beyond 32 bits");
static_assert(kNamespaceHostOffset + kMaxParticipants <= 254u, "namespace host addresses beyond the /24");
static_assert(kMaxDomainId <= 255u, "the domain is an address octet");

}  // namespace flotilla
