"""What the campaign modules share: the campaign file's keys and constants, the error, number
checks, the compact writing of a sweep value and figures in words (lost vessels, NaN, never)."""

import math

CASE_KEYS = {"name", "duration_s", "network", "clock", "set", "faults", "verdict", "sweep"}
SWEEP_KEYS = {"parameter", "unit", "values"}
SWEEP_VAR = "$x"
# A fault of these kinds with `params.probability: 0` does nothing: a sweep point leaves it out.
PROBABILITY_KINDS = ("loss", "duplicate", "reorder")
FAILSAFE_THRUSTS = ("zero", "held")
FAILSAFE_MARGIN_S = 0.2  # sensor timeout (50 ms) plus the command's way to the plant, with room
NETWORKS = ("loopback", "namespaces")
CLOCKS = ("realtime", "lockstep")
VERDICT_KEYS = {"min_separation_m", "converged_after_s", "max_error_after_convergence_m", "max_error_after_fault_m",
                "recovery_within_s", "detect_within_s", "back_within_s", "watchers", "detect_mode",
                "watchdog_zeroes_vessel", "resumes_from_checkpoint", "min_drop_ratio", "max_drop_ratio",
                "min_obstacle_time_s", "plant_resumes_from_checkpoint", "failsafe_thrust", "keeps_mission",
                "gateway_rejoins", "max_transitions_per_vessel_per_s"}
# The mode the watchers must enter, and its reason bit (firmware/README.md).
DETECT_MODES = {"degraded": 4, "failsafe": 2}  # neighbour lost, own sensor stale
NO_MISSION = 1  # the mode reason bit of a vessel without a running mission
WATCHDOG_MARGIN_S = 0.5  # the plant's watchdog (200 ms) plus one trajectory sample
# The launcher applies process faults on its estimate of mission time (the gateway's status records,
# --status-out, polled every 50 ms): within this of the schedule. Detection latency does not use it: it
# is measured from the fault's recorded start (campaign_onsets.py), never with a tolerance.
CLOCK_TOLERANCE_S = 0.1
# A vessel's state in trajectory.csv: a non-finite one means the vessel is lost.
STATE_COLUMNS = ("x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps")
TRAJECTORY_LOST_CAUSE = "non-finite state in trajectory.csv"


class CampaignError(Exception):
    """A campaign file that cannot be run: the message names the file and the key."""


def _is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _short(x):
    return repr(x) if len(repr(x)) <= 40 else repr(x)[:37] + "..."


def value_text(value):
    """A sweep value written compactly, for names and folders: 0.1 -> "0.1", 10.0 -> "10"."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)

def format_lost(lost):
    """The lost vessels in words: "vessel 2 at 13.20 s (non-finite state in trajectory.csv)"."""
    if lost is None:
        return "-"
    if not lost:
        return "none"
    return "; ".join(f"vessel {e['vessel']} at "
                     f"{format(e['t_s'], '.2f') if _is_number(e['t_s']) else '?'} s ({e['cause'] or 'no cause given'})"
                     for e in lost)


def _fmt(x):
    if x is None:
        return "-"
    if isinstance(x, float):
        if math.isnan(x):
            return "NaN (not finite)"
        return "never" if math.isinf(x) else f"{x:.3g}"
    if isinstance(x, list) and all(isinstance(e, dict) and "vessel" in e for e in x):
        return format_lost(x)
    return str(x)


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_json_safe(v) for v in x]
    return x
