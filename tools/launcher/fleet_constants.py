"""The fleet's capacities and network numbering, as the C++ side defines them.

common/fleet_capacity.hpp is the one definition; the build writes it as JSON into
<bin_dir>/fleet_constants.json (tools/fleet_constants/, target flotilla-fleet-constants).
load(bin_dir) returns that JSON as a dict, with a few derived helpers' inputs checked; the
functions below compute what the C++ side computes (participant ids, ports, addresses).
"""

import json
import os

FILE_NAME = "fleet_constants.json"

REQUIRED_KEYS = (
    "max_vessels", "max_neighbours", "max_formation_phases",
    "plant_participant_id", "gateway_participant_id", "gateway_rejoin_participant_id", "vessel_participant_id_offset",
    "first_tool_participant_id", "max_participants", "max_domain_id",
    "port_base", "domain_id_gain", "participant_id_gain", "discovery_unicast_offset", "user_unicast_offset",
    "discovery_server_count", "discovery_server_port_offset", "shm_data_port_base", "shm_data_ports_per_process",
    "loopback_address", "namespace_octet0", "namespace_octet1", "namespace_host_offset",
    "namespace_prefix_length", "namespace_output_port_offset", "topics", "partitions",
)


class FleetConstantsError(RuntimeError):
    pass


def load(bin_dir):
    """The constants of <bin_dir>/fleet_constants.json as a dict; FleetConstantsError if the file
    is missing (build target flotilla-fleet-constants) or lacks a key."""
    path = os.path.join(os.fspath(bin_dir), FILE_NAME)
    try:
        with open(path, encoding="utf-8") as f:
            constants = json.load(f)
    except FileNotFoundError as e:
        raise FleetConstantsError(f"{path} not found: build the target flotilla-fleet-constants") from e
    except (OSError, ValueError) as e:
        raise FleetConstantsError(f"{path}: {e}") from e
    missing = [k for k in REQUIRED_KEYS if k not in constants]
    if missing:
        raise FleetConstantsError(f"{path} lacks {', '.join(missing)}: rebuild flotilla-fleet-constants")
    return constants


def vessel_participant_id(constants, vessel_id):
    return constants["vessel_participant_id_offset"] + int(vessel_id)


def discovery_port(constants, domain, participant_id):
    c = constants
    return (c["port_base"] + c["domain_id_gain"] * int(domain) + c["discovery_unicast_offset"]
            + c["participant_id_gain"] * int(participant_id))


def user_port(constants, domain, participant_id):
    """A participant's user-data unicast port (d3)."""
    return discovery_port(constants, domain, participant_id) - constants["discovery_unicast_offset"] + constants["user_unicast_offset"]


def namespace_output_port(constants, domain, participant_id):
    """common/fleet_capacity.hpp namespace_output_port: the port a participant sends from."""
    return domain_port_range(constants, domain)[0] + constants["namespace_output_port_offset"] + int(participant_id)


def namespace_host_participant_id(constants, participant_id, vessels_per_host=1):
    """common/fleet_capacity.hpp namespace_host_participant_id: vessels share hosts by id."""
    pid, n = int(participant_id), int(vessels_per_host)
    first, last = vessel_participant_id(constants, 1), vessel_participant_id(constants, constants["max_vessels"])
    if n <= 1 or not first <= pid <= last:
        return pid
    vessel_id = pid - constants["vessel_participant_id_offset"]
    return vessel_participant_id(constants, (vessel_id - 1) // n * n + 1)


def discovery_server_port(constants, domain, server):
    """common/fleet_capacity.hpp discovery_server_port: server k's discovery port; k's data port is
    the next one."""
    first, _ = domain_port_range(constants, domain)
    return first + constants["discovery_server_port_offset"] + 2 * int(server)


def shm_data_port_owner(constants, port):
    """The pid of the process whose participant took shared-memory data port `port`
    (common/fleet_capacity.hpp shm_data_port), or None for a port below that range."""
    base = constants["shm_data_port_base"]
    return None if int(port) < base else (int(port) - base) // constants["shm_data_ports_per_process"]


def domain_port_range(constants, domain):
    """[first, end) of the ports of DDS domain `domain`."""
    first = constants["port_base"] + constants["domain_id_gain"] * int(domain)
    return first, first + constants["domain_id_gain"]


def namespace_address_prefix(constants):
    return f"{constants['namespace_octet0']}.{constants['namespace_octet1']}"


def namespace_host_address(constants, domain, participant_id, vessels_per_host=1):
    """common/dds/participant.cpp namespace_host_address."""
    host = namespace_host_participant_id(constants, participant_id, vessels_per_host)
    return f"{namespace_address_prefix(constants)}.{int(domain)}.{constants['namespace_host_offset'] + host}"
