#include "common/dds/participant.hpp"

#include "common/dds/security_diagnosis.hpp"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPFinder.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/utils/md5.h>
#include <memory>
#include <unistd.h>
#include <utility>


namespace flotilla::dds {
namespace {

using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

Duration_t to_duration(double seconds) {
  const double whole = std::floor(seconds);
  return Duration_t(static_cast<std::int32_t>(whole), static_cast<std::uint32_t>((seconds - whole) * 1e9));
}

using ::flotilla::discovery_port;  // common/fleet_capacity.hpp
using ::flotilla::discovery_server_port;
using ::flotilla::kDiscoveryServerCount;

// Shared-memory locators carry a 16-bit host id in address[1..2], and a participant drops SHM
// locators of another host id. Fast DDS 2.9 keeps Host::compute_id() private; this is the same
// computation with public helpers: MD5 over every IPv4 interface address, folded to 16 bits.
std::uint16_t fastdds_host_id() {
  eprosima::fastdds::rtps::LocatorList locators;
  eprosima::fastrtps::rtps::IPFinder::getIP4Address(&locators);
  std::uint16_t id = 0;
  if (locators.size() > 0) {
    MD5 md5;
    for (auto& locator : locators) md5.update(locator.address, sizeof(locator.address));
    md5.finalize();
    for (std::size_t k = 0; k < sizeof(md5.digest); k += 2) {
      id = static_cast<std::uint16_t>(id ^ ((static_cast<std::uint16_t>(md5.digest[k]) << 8) |
                                            static_cast<std::uint16_t>(md5.digest[k + 1])));
    }
  } else {
    id = static_cast<std::uint16_t>(127 | (1 << 8));
  }
  return id;
}

Locator_t shm_locator(std::uint32_t port) {  // port 0: Fast DDS fills in the well-known port
  static const std::uint16_t host_id = fastdds_host_id();
  Locator_t locator;
  locator.kind = LOCATOR_KIND_SHM;
  locator.port = port;
  locator.address[0] = 'U';
  locator.address[1] = static_cast<eprosima::fastrtps::rtps::octet>(host_id & 0xFF);
  locator.address[2] = static_cast<eprosima::fastrtps::rtps::octet>(host_id >> 8);
  return locator;
}

Locator_t udp_locator(const std::string& address, std::uint32_t port) {
  Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(locator, address);
  locator.port = port;
  return locator;
}

using ::flotilla::kLoopbackAddress;
constexpr std::uint32_t kUdpSocketBufferBytes = 4u << 20;

// This process's next participant's shared-memory data port (common/fleet_capacity.hpp
// shm_data_port: never its predecessor's, so that no peer writes into a dead process's segment).
std::uint32_t next_shm_data_port() {
  static std::atomic<std::uint32_t> created{0};
  return ::flotilla::shm_data_port(static_cast<std::uint32_t>(::getpid()), created.fetch_add(1));
}

// DDS Security's builtin plugins (PKI-DH, Permissions, AES-GCM-GMAC) on the fleet's key folder
// (tools/security/make_fleet_pki.py: DIR/identity_ca.pem, DIR/NAME/cert.pem, ...).
bool add_security_properties(const ParticipantOptions& options, eprosima::fastdds::dds::DomainParticipantQos& qos,
                             std::string& error) {
  if (options.security_identity.empty()) {
    error = "DDS Security is on (key folder " + options.security_dir + ") but the participant has no identity";
    return false;
  }
  char resolved[PATH_MAX];
  if (::realpath(options.security_dir.c_str(), resolved) == nullptr) {
    error = "DDS Security: the key folder " + options.security_dir + " does not exist (tools/security/make_fleet_pki.py makes it)";
    return false;
  }
  const std::string dir = resolved;
  const std::string own = dir + "/" + options.security_identity;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", dir + "/identity_ca.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", own + "/cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", own + "/key.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_crl", dir + "/identity_crl.pem"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", dir + "/permissions_ca.pem"},
      {"dds.sec.access.builtin.Access-Permissions.governance", dir + "/governance.p7s"},
      {"dds.sec.access.builtin.Access-Permissions.permissions", own + "/permissions.p7s"},
  };
  auto& properties = qos.properties().properties();
  for (const auto& [name, path] : files) {
    if (::access(path.c_str(), R_OK) != 0) {
      error = "DDS Security: cannot read " + path + " (" + name + "); make the fleet's keys with tools/security/make_fleet_pki.py";
      return false;
    }
    properties.emplace_back(name, "file://" + path);
  }
  properties.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  properties.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  properties.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  return true;
}

// Simple discovery: announce to the well-known discovery ports of `options.peers` (every id when
// empty, outside namespaces).
void add_initial_peers(const ParticipantOptions& options, bool shm_discovery, bool use_udp,
                       eprosima::fastrtps::rtps::BuiltinAttributes& builtin) {
  std::vector<std::int32_t> peers = options.peers;
  if (peers.empty() && !options.network_namespaces) {
    for (std::uint32_t pid = 0; pid < kMaxParticipants; ++pid) peers.push_back(static_cast<std::int32_t>(pid));
  }
  for (const std::int32_t pid : peers) {
    if (pid == options.participant_id || pid < 0 || pid >= static_cast<std::int32_t>(kMaxParticipants)) continue;
    const std::uint32_t port = discovery_port(options.domain_id, static_cast<std::uint32_t>(pid));
    if (options.network_namespaces) {
      builtin.initialPeersList.push_back(udp_locator(namespace_host_address(options.domain_id, pid, options.vessels_per_host), port));
      continue;
    }
    if (shm_discovery) builtin.initialPeersList.push_back(shm_locator(port));
    if (use_udp) builtin.initialPeersList.push_back(udp_locator(kLoopbackAddress, port));
  }
}

// fleet.discovery: server: a client of the fleet's discovery servers (127.0.0.1, the ports of
// common/fleet_capacity.hpp, the GUID prefixes of `fastdds discovery -i k`), pinging them at the
// announcement period until each answers.
bool become_discovery_client(const ParticipantOptions& options, TransportMode transport,
                             eprosima::fastdds::dds::DomainParticipantQos& qos, std::string& error) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  if (transport == TransportMode::kShm || options.network_namespaces || !options.security_dir.empty()) {
    error = "a discovery server's client needs UDP on loopback without DDS Security (transport " +
            std::string(transport_mode_name(transport)) + (options.network_namespaces ? ", network namespaces" : "") +
            (options.security_dir.empty() ? "" : ", security on") + ")";
    return false;
  }
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol = DiscoveryProtocol_t::CLIENT;
  discovery.discoveryServer_client_syncperiod = to_duration(options.announce_period_s);
  for (std::uint32_t k = 0; k < kDiscoveryServerCount; ++k) {
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(static_cast<int>(k), server.guidPrefix)) {
      error = "no discovery server GUID prefix for server " + std::to_string(k);
      return false;
    }
    server.metatrafficUnicastLocatorList.push_back(
        udp_locator(kLoopbackAddress, discovery_server_port(options.domain_id, k)));
    discovery.m_DiscoveryServers.push_back(server);
  }
  return true;
}

}  // namespace

bool parse_transport_mode(const std::string& text, TransportMode& out) {
  if (text == "shm") out = TransportMode::kShm;
  else if (text == "udp") out = TransportMode::kUdp;
  else if (text == "both") out = TransportMode::kBoth;
  else return false;
  return true;
}

const char* transport_mode_name(TransportMode mode) {
  switch (mode) {
    case TransportMode::kShm: return "shm";
    case TransportMode::kUdp: return "udp";
    case TransportMode::kBoth: return "both";
  }
  return "?";
}

void harden_fastdds_environment() {
  ::setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  ::unsetenv("FASTDDS_DEFAULT_PROFILES_FILE");
  ::unsetenv("FASTDDS_ENVIRONMENT_FILE");
  ::unsetenv("ROS_DISCOVERY_SERVER");
  ::unsetenv("ROS_SUPER_CLIENT");
  ::unsetenv("FASTDDS_STATISTICS");
  // FLOTILLA_DDS_LOG=error|warning|info sets Fast DDS's own log (to stdout, so into the process's
  // log); the library's default is error. Info is compiled out of Debian's release build.
  using eprosima::fastdds::dds::Log;
  if (const char* level = std::getenv("FLOTILLA_DDS_LOG")) {
    const std::string text(level);
    if (text == "warning") Log::SetVerbosity(Log::Warning);
    if (text == "info") Log::SetVerbosity(Log::Info);
    if (text == "error") Log::SetVerbosity(Log::Error);
  }
}

std::string namespace_host_address(std::uint32_t domain_id, std::int32_t participant_id, std::int32_t vessels_per_host) {
  return std::to_string(kNamespaceOctet0) + "." + std::to_string(kNamespaceOctet1) + "." + std::to_string(domain_id) + "." +
         std::to_string(static_cast<std::int32_t>(kNamespaceHostOffset) + namespace_host_participant_id(participant_id, vessels_per_host));
}

void shm_capacity_for(ShmRole role, std::size_t vessel_count, ParticipantOptions& options) {
  constexpr std::uint32_t kDefaultCells = 512;
  const auto vessels = static_cast<std::uint32_t>(std::min<std::size_t>(vessel_count, kMaxVessels));
  const std::uint32_t cells_per_vessel = role == ShmRole::kVessel ? 64u : 256u;
  const std::uint32_t bytes_per_vessel = role == ShmRole::kVessel ? 16u * 1024u : 128u * 1024u;
  options.shm_port_cells = std::max(kDefaultCells, cells_per_vessel * vessels);
  options.shm_segment_bytes = std::max(512u * 1024u, bytes_per_vessel * vessels);
}

eprosima::fastdds::dds::DomainParticipant* make_participant(const ParticipantOptions& options, std::string& error) {
  using namespace eprosima::fastdds::dds;
  harden_fastdds_environment();
  if (options.domain_id > kMaxDomainId) {
    error = "DDS domain id must be 0.." + std::to_string(kMaxDomainId) + " (got " + std::to_string(options.domain_id) + ")";
    return nullptr;
  }
  if (options.network_namespaces && (options.participant_id < 0 || options.participant_id >= static_cast<std::int32_t>(kMaxParticipants))) {
    error = "network namespaces need a participant id of 0.." + std::to_string(kMaxParticipants - 1) + " (got " +
            std::to_string(options.participant_id) + ")";
    return nullptr;
  }
  const TransportMode transport = options.wrap_udp || options.network_namespaces ? TransportMode::kUdp : options.transport;
  const std::string host_address = options.network_namespaces
                                       ? namespace_host_address(options.domain_id, options.participant_id, options.vessels_per_host)
                                       : std::string(kLoopbackAddress);
  DomainParticipantQos qos;
  qos.name(options.name);
  // kBoth: discovery over UDP (SHM discovery is slow to open peers' ports), data over SHM between
  // Flotilla's processes (readers offer only SHM, so no sample travels twice), and UDP towards any
  // reader that offers only UDP, such as another vendor's tool.
  const bool use_shm = transport != TransportMode::kUdp;
  const bool use_udp = transport != TransportMode::kShm;
  const bool shm_discovery = transport == TransportMode::kShm;
  const bool udp_data_locator = transport == TransportMode::kUdp;

  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  if (use_shm) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->maxInitialPeersRange = kMaxParticipants;
    // A port whose listener does not answer within this is declared dead and removed, and its
    // readers are sent nothing more over shared memory until both ends have made a new one (what
    // was sent meanwhile is lost, repaired a heartbeat later if reliable) - or never: a listener
    // starved for 250 ms (this project's value until the 32- and 64-vessel fleets) lost its port
    // for good on two loaded cores, and a vessel frozen for 2.5 s (SIGSTOP, fleet_test case i)
    // with the library's 1000 ms was deaf for 2 s after it woke (a CI run that never ended fits
    // a port never made again). A
    // frozen or starved listener's queue fills and further samples are dropped, which costs less;
    // a dead process's port is found by its lock file, not by this check. Opening the port of a
    // frozen listener waits up to this long, once.
    shm->healthy_check_timeout_ms(kShmHealthyCheckTimeoutMs);
    if (options.shm_port_cells > 0) shm->port_queue_capacity(options.shm_port_cells);
    if (options.shm_segment_bytes > 0) shm->segment_size(options.shm_segment_bytes);
    qos.transport().user_transports.push_back(shm);
  }
  if (use_udp) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList = {host_address};
    udp->maxInitialPeersRange = kMaxParticipants;
    if (options.network_namespaces) {
      udp->m_output_udp_socket = static_cast<std::uint16_t>(namespace_output_port(options.domain_id, static_cast<std::uint32_t>(options.participant_id)));
    }
    // The kernel's default socket buffers (rmem_default, 208 KiB here) overflow: in namespaces,
    // where every sample goes over UDP, 5-25 % of the datagrams into each host of 32 vessels on
    // 4 hosts were dropped (RcvbufErrors); on loopback, where only discovery does, 12 % of 1.2
    // million in four loaded 32-vessel lockstep runs, and a lost discovery message waits seconds
    // for its repair. 0 in both with these. The kernel caps them at net.core.rmem_max / wmem_max.
    udp->receiveBufferSize = kUdpSocketBufferBytes;
    udp->sendBufferSize = kUdpSocketBufferBytes;
    if (options.wrap_udp) {
      qos.transport().user_transports.push_back(options.wrap_udp(udp));
    } else {
      qos.transport().user_transports.push_back(udp);
    }
  }

  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE;
  builtin.discovery_config.leaseDuration = to_duration(options.lease_duration_s);
  builtin.discovery_config.leaseDuration_announcementperiod = to_duration(options.announce_period_s);
  builtin.avoid_builtin_multicast = true;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  if (shm_discovery) builtin.metatrafficUnicastLocatorList.push_back(shm_locator(0));
  if (use_udp) builtin.metatrafficUnicastLocatorList.push_back(udp_locator(host_address, 0));
  if (options.discovery_server && !become_discovery_client(options, transport, qos, error)) return nullptr;
  if (!options.discovery_server) add_initial_peers(options, shm_discovery, use_udp, builtin);
  qos.wire_protocol().default_multicast_locator_list.clear();
  qos.wire_protocol().default_unicast_locator_list.clear();
  if (use_shm) qos.wire_protocol().default_unicast_locator_list.push_back(shm_locator(next_shm_data_port()));
  if (udp_data_locator) qos.wire_protocol().default_unicast_locator_list.push_back(udp_locator(host_address, 0));
  qos.wire_protocol().participant_id = options.participant_id;
  if (!options.security_dir.empty() && !add_security_properties(options, qos, error)) return nullptr;

  DomainParticipant* participant =
      DomainParticipantFactory::get_instance()->create_participant(options.domain_id, qos, nullptr, StatusMask::none());
  if (participant == nullptr && !options.security_dir.empty()) {
    const std::string reason = diagnose_identity(options.security_dir, options.security_identity);
    error = "DDS Security refused identity " + options.security_identity + " at join: " +
            (reason.empty() ? "its certificate verifies, so its permissions or the fleet's governance (" +
                                  options.security_dir + ") do not admit it to domain " + std::to_string(options.domain_id)
                            : reason);
  } else if (participant == nullptr) {
    error = "Fast DDS refused to create the participant (domain " + std::to_string(options.domain_id) +
            ", participant id " + std::to_string(options.participant_id) + ", transport " +
            transport_mode_name(transport) + " on " + host_address + (options.wrap_udp ? " with a wrapped UDP transport" : "") +
            "); is another process using that id?";
  }
  return participant;
}

void destroy_participant(eprosima::fastdds::dds::DomainParticipant* participant) {
  if (participant == nullptr) return;
  participant->delete_contained_entities();
  eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

}  // namespace flotilla::dds
