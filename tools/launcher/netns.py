"""Glue to tools/netns/namespaces.py for fleet.network: namespaces (each process its own network
host, tools/netns/README.md)."""

import os
import shutil

from launcher import constants, paths
from launcher.common import UsageError


def _module():
    return paths.load_module("flotilla_netns", paths.NETNS_MODULE)


def fleet_network(info, domain, children):
    """For fleet.network namespaces: the run's FleetNetwork (not yet created), with every
    child's command line prefixed to run in its host's namespace. None on loopback."""
    if info.get("network", "loopback") != "namespaces":
        return None
    missing = [tool for tool in ("ip", "nft") if shutil.which(tool) is None]
    if os.geteuid() != 0 or missing:
        raise UsageError("fleet.network namespaces needs root and iproute2 and nftables"
                         + (f" (missing: {', '.join(missing)})" if missing else " (not running as root)")
                         + "; nothing started")
    network = _module().FleetNetwork(domain, constants.participant_ids(info["vessel_ids"]),
                                     vessels_per_host=int(info.get("vessels_per_host", 1)))
    for c in children:
        c.argv = network.exec_prefix(c.label) + c.argv
    return network


def network_error():
    return _module().NamespaceError
