"""The fleet's numbering as the launcher uses it: the largest DDS domain id, the participant ids
(plant, gateway, vessel i), a domain's port range. Read through fleet_constants.py from
<bin dir>/fleet_constants.json, which the build writes from common/fleet_capacity.hpp.

A bin dir without that file, or with one unreadable or lacking a key, is a usage error (build
first). Nothing in the launcher holds a number of the fleet's numbering.
"""

import os

from launcher import fleet_constants, paths
from launcher.common import UsageError

_cache = {}


def constants():
    """The constants of the current bin dir, loaded once per bin dir."""
    where = paths.bin_dir()
    if where not in _cache:
        if not os.path.exists(os.path.join(where, fleet_constants.FILE_NAME)):
            raise UsageError(f"{os.path.join(where, fleet_constants.FILE_NAME)} not found; build first: {paths.BUILD_HINT}")
        else:
            try:
                _cache[where] = fleet_constants.load(where)
            except fleet_constants.FleetConstantsError as e:  # there, but unreadable or stale
                raise UsageError(str(e)) from None
    return _cache[where]


def max_domain_id():
    return int(constants()["max_domain_id"])


def gateway_participant_id():
    return int(constants()["gateway_participant_id"])


def participant_ids(vessel_ids):
    """{host label: participant id} of the fleet: plant, gateway, "vessel i" (the network
    namespaces number their hosts by these, as common/dds/participant.cpp does)."""
    c = constants()
    ids = {"plant": int(c["plant_participant_id"]), "gateway": int(c["gateway_participant_id"])}
    ids.update({f"vessel {int(v)}": fleet_constants.vessel_participant_id(c, int(v)) for v in vessel_ids})
    return ids


def shm_data_port_owner(port):
    """The pid whose participant took shared-memory data port `port`, or None (a well-known port)."""
    return fleet_constants.shm_data_port_owner(constants(), port)


def domain_port_range(domain):
    """[first, end) of the ports of DDS domain `domain` (Fast DDS' default port mapping)."""
    return fleet_constants.domain_port_range(constants(), domain)
