"""The scenario as the launcher sees it before anything starts: validated once by
flotilla-scenario-info (its JSON facts), and what lockstep cannot apply."""

import json
import subprocess
import sys

from launcher import constants, paths
from launcher.common import EXIT_USAGE, UsageError, describe_end

# The kinds lockstep applies, at simulated time, so that no tick waits (deterministic, like the rest
# of lockstep): the plant's sensor and actuator kinds (a dropout by the vessel, which drops the
# sample it still receives), and the network kinds on the links between the vessels and the plant,
# by each receiver on the samples it takes in (common/config/lockstep_link_faults.hpp). A fault on
# a gateway link would only cut the record, and the launcher's process faults follow the wall clock.
LOCKSTEP_FAULT_KINDS = {"sensor_dropout", "sensor_freeze", "sensor_noise_burst", "sensor_bias", "thruster_lost",
                        "thruster_limit", "loss", "bursty_loss", "delay", "duplicate", "reorder", "partition"}
LOCKSTEP_MAX_DELAY_PERIODS = 62  # a vessel keeps its neighbours' and its own last 64 samples


def scenario_info(scenario, overrides):
    """Validate the scenario once with flotilla-scenario-info; return its JSON facts."""
    binary = paths.find_binary(paths.SCENARIO_INFO_BINARY)
    argv = [binary, scenario]
    for kv in overrides:
        argv += ["--set", kv]
    try:
        result = subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                                timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise UsageError(f"cannot validate the scenario with {binary}: {e}") from None
    if result.returncode == EXIT_USAGE:
        sys.stderr.write(result.stderr)  # the loader's one-line message, unchanged
        sys.stderr.flush()
        raise UsageError(f"scenario {scenario} refused; nothing started")
    if result.returncode != 0:
        raise UsageError(f"{paths.SCENARIO_INFO_BINARY} {describe_end(result.returncode)}: "
                         f"{result.stderr.strip()}")
    try:
        info = json.loads(result.stdout)
        [int(i) for i in info["vessel_ids"]], float(info["duration_s"])
        int(info["domain_id"]), str(info["transport"])
    except (ValueError, KeyError, TypeError) as e:
        raise UsageError(f"{paths.SCENARIO_INFO_BINARY} printed unexpected output ({e}): "
                         f"{result.stdout.strip()!r}") from None
    return info


def lockstep_refusal(info):
    """Why lockstep cannot apply the scenario's faults (None: it can)."""
    kinds = sorted(set(info.get("fault_kinds", [])) - LOCKSTEP_FAULT_KINDS)
    if kinds:
        return (f"faults of kind {', '.join(kinds)} run in real time only (lockstep applies "
                f"{', '.join(sorted(LOCKSTEP_FAULT_KINDS))}, the network kinds between the vessels and the plant)")
    period_ms = 1000.0 / float(info.get("control_rate_hz", 100.0))
    gateway = constants.gateway_participant_id()
    for k, f in enumerate(info.get("network_faults", [])):
        if any(gateway in link for link in f["links"]):
            return (f"network fault {k + 1} ({f['kind']}) touches the gateway: in lockstep network faults act "
                    "on the links between the vessels and the plant only")
        late_ms = f["delay_ms"] + f["jitter_ms"] + f.get("reorder_delay_ms", 0.0)
        if late_ms > LOCKSTEP_MAX_DELAY_PERIODS * period_ms:
            return (f"network fault {k + 1} ({f['kind']}) delays up to {late_ms:g} ms: lockstep keeps "
                    f"{LOCKSTEP_MAX_DELAY_PERIODS} control periods ({LOCKSTEP_MAX_DELAY_PERIODS * period_ms:g} ms)")
    return None
