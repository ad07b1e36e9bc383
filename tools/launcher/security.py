"""The fleet's DDS Security keys for a run (fleet.security on): made with
tools/security/make_fleet_pki.py in RUN_DIR/keys, or in the scenario's fleet.keys_dir (made there
if missing, reused if it holds the keys of this fleet), and handed to every process with
--security-dir. flotilla-dds-pingpong gets its own identities (dds_ping, dds_pong)."""

import json
import os
import shutil
import sys
import time

from launcher import constants, paths
from launcher.common import UsageError

KEYS_DIR_NAME = "keys"
TOOL_IDENTITIES = ("dds_ping", "dds_pong")


def _pki_module():
    return paths.load_module("flotilla_make_fleet_pki", os.path.join(paths.TOOLS_DIR, "security", "make_fleet_pki.py"))


def _matches(keys_dir, info, domain, clean):
    """Whether keys_dir holds keys for this fleet on `domain`; clean: and none of its identities is
    a refusal test's (expired, revoked, rogue), as keys the launcher made itself must be."""
    try:
        with open(os.path.join(keys_dir, "pki.json")) as f:
            pki = json.load(f)
    except (OSError, ValueError):
        return False
    identities = pki.get("identities", {})
    wanted = {"plant", "gateway", *TOOL_IDENTITIES, *(f"vessel_{int(v)}" for v in info["vessel_ids"])}
    tainted = any(e.get("expired") or e.get("revoked") or e.get("rogue") for e in identities.values())
    return (pki.get("domain_id") == domain and pki.get("tool_domain_id") == baseline_domain(domain)
            and wanted <= set(identities) and not (clean and tainted))


def baseline_domain(domain):
    """The domain of the DDS ping-pong baseline beside a fleet on `domain` (flotilla timing)."""
    return domain + 1 if domain < constants.max_domain_id() else domain - 1


def fleet_keys(info, run_dir, domain):
    """The key folder of this run on DDS domain `domain` (None with security off), made if needed;
    progress on stderr."""
    if not info.get("security"):
        return None
    named = info.get("keys_dir")
    if named and os.path.isdir(named):  # the scenario's: used as it is, if it is this fleet's
        if not _matches(named, info, domain, clean=False):
            raise UsageError(f"fleet.keys_dir {named} does not hold this fleet's keys (domain {domain}, vessels "
                             f"{', '.join(str(v) for v in info['vessel_ids'])}); remove it and it is made again")
        return os.path.abspath(named)
    keys_dir = named or os.path.join(run_dir, KEYS_DIR_NAME)
    if os.path.isdir(keys_dir):  # an earlier run's in this folder: reused if this fleet's
        if _matches(keys_dir, info, domain, clean=True):
            return os.path.abspath(keys_dir)
        shutil.rmtree(keys_dir)
    started = time.monotonic()
    try:
        _pki_module().make_fleet_pki(keys_dir, constants.constants(), max(int(v) for v in info["vessel_ids"]),
                                     domain, TOOL_IDENTITIES, tool_domain=baseline_domain(domain))
    except (RuntimeError, ValueError, OSError) as e:
        raise UsageError(f"cannot make the fleet's DDS Security keys in {keys_dir}: {e}") from None
    print(f"flotilla: DDS Security keys for {len(info['vessel_ids']) + 2} participants in {keys_dir} "
          f"({time.monotonic() - started:.1f} s)", file=sys.stderr, flush=True)
    return os.path.abspath(keys_dir)
