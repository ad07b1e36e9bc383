"""fleet.discovery: server. The fleet's Fast DDS discovery servers as processes of the run:
fast-discovery-server (the program behind `fastdds discovery`, Debian's fastdds-tools), server k
started as `-i k` (the GUID prefix every client expects of server k) with a profile written into
DIR/discovery/server-k.xml that keeps it on 127.0.0.1: UDPv4 only, bound to loopback, no
multicast, its discovery and data ports the domain's (common/fleet_capacity.hpp). Two servers,
the second a backup: every client announces itself to both, so discovery goes on while either
lives. They run at SCHED_FIFO at the scenario's comms priority (firmware.realtime), as the DDS
threads of the processes they serve. Fast DDS 2.9.1's discovery server has no DDS Security; the loader refuses server with
security on."""

import os
import shutil
import signal
from xml.sax.saxutils import escape

from launcher import constants
from launcher.common import UsageError
from launcher.fleet_constants import discovery_server_port

SERVER_PROGRAM = "fast-discovery-server"
DISCOVERY_DIR = "discovery"
ROLE_PREFIX = "discovery-server-"
LEASE_S = 10.0         # as every participant's (common/dds/participant.hpp)
ANNOUNCE_S = 0.25


def server_program():
    path = shutil.which(SERVER_PROGRAM)
    if path is None:
        raise UsageError(f"fleet.discovery server needs {SERVER_PROGRAM} (`fastdds discovery`, Debian package "
                         "fastdds-tools; tools/setup.sh installs it); nothing started")
    return path


def _duration(seconds):
    whole = int(seconds)
    return f"<sec>{whole}</sec><nanosec>{int(round((seconds - whole) * 1e9))}</nanosec>"


def server_profile(domain, server):
    """The XML profile of discovery server `server` of a fleet on DDS domain `domain`."""
    c = constants.constants()
    address = escape(c["loopback_address"])
    port = discovery_server_port(c, domain, server)

    def locator(p):
        return f"<locator><udpv4><address>{address}</address><port>{p}</port></udpv4></locator>"
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>flotilla_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>{address}</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="flotilla_discovery_server_{server}" is_default_profile="true">
      <rtps>
        <name>flotilla-discovery-server-{server}</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>flotilla_loopback_udp</transport_id></userTransports>
        <defaultUnicastLocatorList>{locator(port + 1)}</defaultUnicastLocatorList>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <leaseDuration>{_duration(LEASE_S)}</leaseDuration>
            <leaseAnnouncement>{_duration(ANNOUNCE_S)}</leaseAnnouncement>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <metatrafficUnicastLocatorList>{locator(port)}</metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
"""


def _profile_path(out_dir, server):
    return os.path.join(out_dir, DISCOVERY_DIR, f"server-{server}.xml")


def _server_count():
    return int(constants.constants()["discovery_server_count"])


def discovery_children(info, out_dir, make_child):
    """The discovery servers' FleetChild objects (none with simple discovery); nothing written
    (write_profiles writes their profiles). make_child(role, argv, log_path) builds one."""
    if info.get("discovery") != "server":
        return []
    program = server_program()
    # At the fleet's DDS threads' priority: at normal priority, 64 vessels' SCHED_FIFO threads
    # starved the servers, and the participants they relay lost each other once their leases ran out.
    priority = int(info.get("realtime", {}).get("comms_fifo_priority", 0))
    fifo_priority = priority if priority > 0 else None
    children = []
    for k in range(_server_count()):
        child = make_child(f"{ROLE_PREFIX}{k}", [program, "-i", str(k), "-x", _profile_path(out_dir, k)],
                           os.path.join(out_dir, "logs", f"{ROLE_PREFIX}{k}.log"))
        child.stop_signal = signal.SIGINT  # the program's only clean stop
        child.fifo_priority = fifo_priority
        children.append(child)
    return children


def write_profiles(info, domain, out_dir):
    """DIR/discovery/server-k.xml for each server (nothing with simple discovery)."""
    if info.get("discovery") != "server":
        return
    os.makedirs(os.path.join(out_dir, DISCOVERY_DIR), exist_ok=True)
    for k in range(_server_count()):
        with open(_profile_path(out_dir, k), "w", encoding="utf-8") as f:
            f.write(server_profile(domain, k))
