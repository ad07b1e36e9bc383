// Every DDS participant of Flotilla is made here, loopback only: shared memory and/or UDPv4 on
// 127.0.0.1, unicast discovery to the well-known ports of participant ids 0..max_participants-1,
// no multicast locator anywhere, no XML profile read. Fast DDS's default (multicast on every
// interface) is never used. The one exception to loopback is a fleet in network namespaces made
// by tools/flotilla (tools/netns/): UDP on the namespace's own private address, unicast peers.
// With fleet.discovery: server a participant discovers through the fleet's two discovery servers
// on 127.0.0.1 (tools/launcher/discovery.py) instead of announcing itself to every peer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/fleet_capacity.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
}
namespace eprosima::fastdds::rtps {
struct TransportDescriptorInterface;
struct UDPv4TransportDescriptor;
}

namespace flotilla::dds {

enum class TransportMode {
  kShm,   // shared memory only (discovery and data)
  kUdp,   // UDPv4 on 127.0.0.1 only
  kBoth,  // discovery over UDP, data over SHM between Flotilla processes and over UDP to readers
          // that offer only UDP (DDS tools of other vendors can join and read over UDP)
};

// "shm" | "udp" | "both"; false on anything else.
bool parse_transport_mode(const std::string& text, TransportMode& out);
const char* transport_mode_name(TransportMode mode);

// Participant ids: fixed per role so that discovery peers are known and ports never race.
// Defined once in common/fleet_capacity.hpp; these names stay available here.
using ::flotilla::kFirstToolParticipantId;
using ::flotilla::kGatewayRejoinParticipantId;
using ::flotilla::kGatewayParticipantId;
using ::flotilla::kMaxParticipants;
using ::flotilla::kPlantParticipantId;
using ::flotilla::vessel_participant_id;

// The participant ids of a fleet of vessels 1..vessel_count: the plant, the gateway (both of its
// ids), each vessel.
inline std::vector<std::int32_t> fleet_participant_ids(std::size_t vessel_count) {
  std::vector<std::int32_t> ids{kPlantParticipantId, kGatewayParticipantId, kGatewayRejoinParticipantId};
  for (std::size_t k = 1; k <= vessel_count; ++k) ids.push_back(vessel_participant_id(static_cast<std::int32_t>(k)));
  return ids;
}

// Network namespaces (fleet.network: namespaces, tools/netns/README.md): the host of a participant
// on a private subnet, 10.231.<domain>.<10 + namespace_host_participant_id>: its own with one vessel
// a host, its vessel group's first with several (common/fleet_capacity.hpp).
std::string namespace_host_address(std::uint32_t domain_id, std::int32_t participant_id, std::int32_t vessels_per_host = 1);

struct ParticipantOptions {
  std::uint32_t domain_id = 0;
  TransportMode transport = TransportMode::kBoth;
  std::int32_t participant_id = -1;  // -1: the library picks the first free one
  std::string name = "flotilla";
  // A killed peer is forgotten by DDS after this. Liveness of vessels is judged from their
  // NavState stamps, not from DDS leases; a long lease also makes rare a Fast DDS 2.9.1 race (a
  // remote participant's lease check running after its data was released, which aborts at
  // shutdown of large fleets because Debian's build keeps its asserts).
  double lease_duration_s = 10.0;
  double announce_period_s = 0.25;   // short, so that a late joiner is found quickly
  // The simulation harness's hook (harness/README.md, network fault injection): when set, the
  // participant's UDPv4 transport is handed to it and the participant sends through what it
  // returns, with UDP only whatever `transport` says (shared memory would carry data past the
  // faults). The DDS layer knows nothing else of the harness.
  using UdpTransportWrapper = std::function<std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface>(
      std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor>)>;
  UdpTransportWrapper wrap_udp;
  // Network namespaces: when true, the participant binds UDP to its own namespace address
  // (namespace_host_address of participant_id, which must be given) and discovers the hosts of
  // `peers` at theirs, UDP only. False: loopback, as above.
  bool network_namespaces = false;
  // Namespaces: vessels sharing one host (fleet.vessels_per_host). They share its address, and
  // each participant's UDP output is bound to its own port (namespace_output_port), so that the
  // hosts' nftables rules tell the processes of one host apart.
  std::int32_t vessels_per_host = 1;
  // The participant ids this one announces itself to (its discovery peers): the fleet's processes
  // (fleet_participant_ids), or empty for every id 0..kMaxParticipants-1 (a tool, which does not
  // know the fleet's size). A participant that announces itself to one of the fleet's is answered,
  // so a tool is still found; announcing to every possible id made discovery traffic grow with
  // the capacity, not the fleet. Namespaces need the list.
  std::vector<std::int32_t> peers;
  // fleet.discovery: server: discover through the fleet's kDiscoveryServerCount discovery servers
  // (common/fleet_capacity.hpp, started by tools/flotilla) as their client, over UDP on
  // 127.0.0.1, instead of announcing to every peer. `peers` is then unused. Data still flows
  // peer to peer on `transport`. Not with network namespaces or DDS Security (Fast DDS 2.9.1's
  // discovery server has no security).
  bool discovery_server = false;
  // DDS Security (fleet.security, tools/security/README.md): the fleet's key folder made by
  // tools/security/make_fleet_pki.py and this participant's identity in it ("plant", "gateway",
  // "vessel_3", a tool's name). Empty security_dir: security off, a plain participant.
  std::string security_dir;
  std::string security_identity;
  // Shared memory (shm_capacity_for): the cells of this participant's own port, which are also
  // the buffers its segment can hold at once, and the segment's bytes. 0: the library's 512 and
  // 512 KiB.
  std::uint32_t shm_port_cells = 0;
  std::uint32_t shm_segment_bytes = 0;
};

// Shared memory sized for a fleet of `vessel_count`. Fast DDS's 512 cells are 8 lockstep ticks of
// the plant's 64 samples at 32 vessels: a listener starved for longer had the oldest buffers of
// the writer's segment invalidated (RTPS_TRANSPORT_SHM "Buffer is being invalidated") or its full
// port drop them, and the reliable repairs overflowed again. Per vessel of the fleet: the plant
// and the gateway (whose port takes every vessel's truth, NavState and telemetry) 256 cells and
// 128 KiB (a sample's message is a few hundred bytes); a vessel (its NavState goes to every
// other) 64 cells and 16 KiB, at least the library's 512 KiB: a segment is written through at
// start, so it is resident memory, which a vessel keeps small. A gateway port 4 times larger made
// the plant's segment the one that overflowed (23,000 invalidations in a run). Measurements:
// README.md, "Lockstep truth loses no tick".
enum class ShmRole { kPlant, kGateway, kVessel };
// How long a shared-memory port's listener may not answer before the port is declared dead
// (make_participant says why it is long); Fast DDS's default is 1000 ms.
inline constexpr std::uint32_t kShmHealthyCheckTimeoutMs = 10'000;
void shm_capacity_for(ShmRole role, std::size_t vessel_count, ParticipantOptions& options);

// Clears the environment variables through which Fast DDS would read XML profiles or switch
// discovery mode. Called by make_participant.
void harden_fastdds_environment();

// An enabled participant, or nullptr (with the reason in `error`).
eprosima::fastdds::dds::DomainParticipant* make_participant(const ParticipantOptions& options, std::string& error);

// Deletes every entity of the participant, then the participant.
void destroy_participant(eprosima::fastdds::dds::DomainParticipant* participant);

}  // namespace flotilla::dds
