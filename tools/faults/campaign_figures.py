"""The figures of one case from its run directory (trajectory.csv, metrics.json, modes.csv,
telemetry.csv, network.json, logs/): separation, tracking errors, recovery, detection and return,
thrust while dead or in failsafe, checkpoint resumes, obstacles, drops, transitions, lost vessels."""

import csv
import json
import math
import os
import re

from campaign_common import (DETECT_MODES, FAILSAFE_MARGIN_S, NO_MISSION, STATE_COLUMNS,
                             TRAJECTORY_LOST_CAUSE, WATCHDOG_MARGIN_S, _is_number)
from campaign_file import fault_window_records
from campaign_onsets import case_fault_start

def _number(text):
    """A CSV field as a float; NaN for an empty or malformed one (never an exception)."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _trajectory(run_dir):
    """trajectory.csv as {t: [row, ...]}, the fields as floats (NaN where not a number); rows without a
    time or a vessel are skipped."""
    rows = {}
    with open(os.path.join(run_dir, "trajectory.csv"), encoding="utf-8") as f:
        for r in csv.DictReader(f):
            t, vessel = _number(r.get("t_s")), _number(r.get("vessel"))
            if not math.isfinite(t) or not math.isfinite(vessel):
                continue
            row = {k: _number(v) for k, v in r.items() if k is not None}
            row["vessel"] = int(vessel)
            rows.setdefault(t, []).append(row)
    return rows


def read_errors(run_dir):
    """{t: (max tracking error over vessels, min pairwise distance)} from trajectory.csv; NaN where a
    vessel's position is not finite (a NaN is never taken as the max or min)."""
    out = {}
    for t, vessels in sorted(_trajectory(run_dir).items()):
        errs = [math.hypot(v["x_m"] - v["x_d_m"], v["y_m"] - v["y_d_m"]) for v in vessels]
        finite = all(math.isfinite(v[k]) for v in vessels for k in ("x_m", "y_m", "x_d_m", "y_d_m"))
        err = max(errs) if finite and errs else (math.nan if errs else 0.0)
        pos = [(v["x_m"], v["y_m"]) for v in vessels]
        if all(math.isfinite(c) for p in pos for c in p):
            dmin = min((math.hypot(a[0] - b[0], a[1] - b[1]) for i, a in enumerate(pos) for b in pos[i + 1:]),
                       default=math.inf)
        else:
            dmin = math.nan
        out[t] = (err, dmin)
    return out


def lost_vessels(run_dir, metrics):
    """[{vessel, t_s, cause}] of the vessels lost in the run, by time: metrics.json's lost_vessels when
    it has that key (the plant's record), else each vessel whose state in trajectory.csv becomes
    non-finite, at its first such sample."""
    recorded = metrics.get("lost_vessels")
    if isinstance(recorded, list):
        out = []
        for e in recorded:
            if isinstance(e, dict):
                out.append({"vessel": e.get("vessel"), "t_s": e.get("t_s"), "cause": str(e.get("cause", ""))})
        return sorted(out, key=lambda e: (e["t_s"] if _is_number(e["t_s"]) else math.inf, str(e["vessel"])))
    first = {}
    for t, vessels in sorted(_trajectory(run_dir).items()):
        for v in vessels:
            if v["vessel"] not in first and not all(math.isfinite(v.get(k, math.nan)) for k in STATE_COLUMNS):
                first[v["vessel"]] = t
    return [{"vessel": vessel, "t_s": t, "cause": TRAJECTORY_LOST_CAUSE}
            for vessel, t in sorted(first.items(), key=lambda item: (item[1], item[0]))]


def transitions_rate(modes, vessel_ids, start_s, end_s):
    """The worst vessel's mode transitions with t in [start_s, end_s], per second of that window (None
    for a window of no length: no rate over an empty window). The return to waiting as the mission
    stops is not counted (it is the mission's end, not the link's)."""
    counts = {v: 0 for v in vessel_ids}
    for m in modes:
        if m.get("to") == "waiting" and m.get("reason", 0) & NO_MISSION:
            continue
        if start_s <= m["t_s"] <= end_s:
            counts[m["vessel"]] = counts.get(m["vessel"], 0) + 1
    worst = max(counts.values(), default=0)
    if end_s - start_s <= 0:
        return None
    return worst / (end_s - start_s)


def read_modes(run_dir):
    with open(os.path.join(run_dir, "modes.csv"), encoding="utf-8") as f:
        return [{"t_s": float(r["t_s"]), "vessel": int(r["vessel"]), "from": r["from_mode"], "to": r["to_mode"],
                 "reason": int(r["reason"])} for r in csv.DictReader(f)]


def _max_or_none(values):
    """The largest value, None if there is none; NaN if one is NaN (a diverged run is no small error)."""
    values = [v for v in values if v is not None]
    if any(math.isnan(v) for v in values):
        return math.nan
    return max(values) if values else None


def _separation(metrics, errors):
    """metrics.json's min pairwise distance; when null there (not finite: a diverged run), the
    trajectory's samples say which: NaN or their minimum."""
    separation = metrics.get("min_pairwise_distance_m")
    if not _is_number(separation) and errors:
        distances = [d for _, d in errors.values()]
        separation = math.nan if any(math.isnan(d) for d in distances) else min(distances)
    return separation


def _recovery_time(errors, last_end, bound):
    """From the fault's end to the last sample above the bound (inf: still above at the end; None:
    no sample after the fault, a run cut short); a NaN error is above any bound."""
    late = [t for t, (e, _) in errors.items() if t >= last_end and not e <= bound]
    if not any(t >= last_end for t in errors):
        return None
    if not late:
        return 0.0
    if max(late) >= max(errors):
        return math.inf
    return max(late) - last_end


def _detection(modes, watchers, mode, fault_start, last_end):
    """(detection latency of the worst watcher, back to nominal of the worst watcher, the false
    detections). Latency: the watcher's first transition into `mode` (with its reason bit) at or
    after the fault's true start, minus that start, on the vessel's own clock (modes.csv), never
    clamped (inf: never). A watcher already in that mode at the fault's start (entered before it,
    not left) made a false detection: {vessel, t_s}, its latency negative. None: no watcher, or no
    record of the fault's start."""
    if fault_start is None or not watchers:
        return None, None, []
    detect, back, false = [], [], []
    for v in watchers:
        mine = sorted((m for m in modes if m["vessel"] == v), key=lambda m: m["t_s"])
        entered = [m["t_s"] for m in mine if m["to"] == mode and m["reason"] & DETECT_MODES[mode]]
        before = [m for m in mine if m["t_s"] < fault_start]
        if before and before[-1]["to"] == mode and before[-1]["reason"] & DETECT_MODES[mode]:
            false.append({"vessel": v, "t_s": before[-1]["t_s"]})
            detect.append(before[-1]["t_s"] - fault_start)
            d = [before[-1]["t_s"]]
        else:
            d = [t for t in entered if t >= fault_start]
            detect.append(d[0] - fault_start if d else math.inf)
        # The first return to nominal after the detection (straight, or through degraded while the
        # neighbours' NavStates are fresh again). A vessel's mission time is its sensor's: while
        # the plant is frozen it stands still, and the plant catches up after, so a return can be
        # stamped before the fault's end on the launcher's clock (counted as 0).
        b = [m["t_s"] for m in mine if m["to"] == "nominal" and d and m["t_s"] >= d[0]]
        back.append(max(0.0, b[0] - last_end) if b else math.inf)
    return max(detect), max(back), false


def _rule_figures(case, run_dir, metrics, modes, watchers, first_start, last_end, vessel_ids):
    """The figures only some verdict rules ask for (and the network's, in namespaces)."""
    verdict, fig = case["verdict"], {}
    if "watchdog_zeroes_vessel" in verdict:
        fig["thrust_while_dead_n"] = _max_thrust(run_dir, verdict["watchdog_zeroes_vessel"], first_start, last_end)
    if "resumes_from_checkpoint" in verdict:
        fig["resumed_from_checkpoint"] = _resumed(run_dir, f"vessel-{verdict['resumes_from_checkpoint']}")
    if verdict.get("plant_resumes_from_checkpoint"):
        fig["plant_resumed_from_checkpoint"] = _resumed(run_dir, "plant", "resumed from checkpoint")
        fig["vessels_unheard_by_restarted_plant"] = _unheard_by_restarted_plant(run_dir, vessel_ids)
    if "failsafe_thrust" in verdict:
        thrusts = [_max_thrust(run_dir, v, first_start, last_end, FAILSAFE_MARGIN_S) for v in watchers]
        fig["failsafe_thrust_n"] = None if None in thrusts else _max_or_none(thrusts)  # a watcher without samples
    if "min_obstacle_time_s" in verdict:
        fig["obstacle_time_s"] = _obstacle_time(run_dir, watchers, first_start, last_end)
    if verdict.get("keeps_mission"):
        fig["mission_left"] = sum(1 for m in modes if m["reason"] & NO_MISSION and m["t_s"] < case["duration_s"])
    if "gateway_rejoins" in verdict:
        fig["gateway_rejoins"] = metrics.get("gateway_rejoins")
        fig["truth_samples_missing"] = metrics.get("truth_samples_missing")
    if case.get("network") == "namespaces":
        fig.update(_network_drops(run_dir))
    return fig


def case_figures(case, run_dir, vessel_ids):
    """The figures of one case from its run directory."""
    verdict = case["verdict"]
    records = fault_window_records(case)
    windows = [(w["kind"], w["start_s"], w["end_s"]) for w in records]
    first_start = min((w[1] for w in windows), default=0.0)
    last_end = max((w[2] for w in windows), default=0.0)
    errors = read_errors(run_dir)
    with open(os.path.join(run_dir, "metrics.json"), encoding="utf-8") as f:
        metrics = json.load(f)
    modes = read_modes(run_dir)
    converged = float(verdict.get("converged_after_s", 30.0))
    # the transitions' window: the faults' span, the whole run without a fault
    span = (first_start, last_end) if windows else (0.0, float(case["duration_s"]))
    fig = {
        "min_separation_m": _separation(metrics, errors),
        "max_error_during_fault_m": _max_or_none(e for t, (e, _) in errors.items()
                                                 if any(s <= t < e_ for _, s, e_ in windows) and t >= converged),
        "max_error_after_fault_m": _max_or_none(e for t, (e, _) in errors.items() if t >= last_end),
        "max_error_after_convergence_m": _max_or_none(e for t, (e, _) in errors.items() if t >= converged),
        "recovery_time_s": None,
        "detection_latency_s": None,
        "back_to_nominal_s": None,
        "false_detections": [],
        "mode_timeline": modes,
        "fault_windows": records,
        "transitions_per_vessel_per_s": transitions_rate(modes, vessel_ids, *span),
        "lost_vessels": lost_vessels(run_dir, metrics),
    }
    bound = verdict.get("max_error_after_fault_m")
    if bound is not None and last_end < case["duration_s"]:
        fig["recovery_time_s"] = _recovery_time(errors, last_end, bound)
    watchers = verdict.get("watchers", list(vessel_ids))
    if "detect_within_s" in verdict or "back_within_s" in verdict:
        start, maker, unrecorded = case_fault_start(run_dir, case)
        fig["fault_start_s"], fig["fault_start_by"], fig["faults_unrecorded"] = start, maker, unrecorded
        fig["detection_latency_s"], fig["back_to_nominal_s"], fig["false_detections"] = _detection(
            modes, watchers, verdict.get("detect_mode", "degraded"), start, last_end)
    fig.update(_rule_figures(case, run_dir, metrics, modes, watchers, first_start, last_end, vessel_ids))
    return fig


def _obstacle_time(run_dir, watchers, start_s, end_s):
    """The shortest, over the watchers, span from the first to the last telemetry sample within the
    fault (plus a second) that shows a silent neighbour kept as an obstacle (0: never; None: a
    watcher with no telemetry at all in that window, or no watcher)."""
    spans = {v: [] for v in watchers}
    seen = set()
    with open(os.path.join(run_dir, "telemetry.csv"), newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            t, v = float(row["t_s"]), int(row["vessel"])
            if v in spans and start_s <= t <= end_s + 1.0:
                seen.add(v)
                if int(row["obstacle_count"]) > 0:
                    spans[v].append(t)
    if not spans or seen != set(spans):
        return None
    return min((max(ts) - min(ts) if ts else 0.0) for ts in spans.values())


def _network_drops(run_dir):
    """Packets sent and dropped by nftables on the links of the run's network faults."""
    with open(os.path.join(run_dir, "network.json"), encoding="utf-8") as f:
        network = json.load(f)
    faulted = {tuple(link) for entry in network["faults"] for link in entry.get("links", [])}
    links = [e for e in network["links"] if (e["from"], e["to"]) in faulted]
    packets = sum(e["packets"] for e in links)
    dropped = sum(e["dropped"] for e in links)
    return {"network_packets": packets, "network_dropped": dropped,
            "network_drop_ratio": dropped / packets if packets else None}


def _max_thrust(run_dir, vessel, start_s, end_s, margin_s=WATCHDOG_MARGIN_S):
    """The largest |tau| the plant applied to the vessel from start_s + margin_s (the watchdog's
    time, by default) until end_s; NaN if one was not finite; None if the trajectory has no sample
    of the vessel in that window (no thrust measured is no zero thrust)."""
    worst = None
    for t, rows in _trajectory(run_dir).items():
        for r in rows:
            if r["vessel"] == vessel and start_s + margin_s <= t < end_s:
                taus = [abs(r.get(k, math.nan)) for k in ("tau_x_n", "tau_y_n", "tau_n_nm")]
                if worst is not None and math.isnan(worst) or any(math.isnan(x) for x in taus):
                    worst = math.nan
                else:
                    worst = max(worst or 0.0, *taus)
    return worst


def _resumed(run_dir, process, line="resuming from checkpoint"):
    """True if a restart of the process ("vessel-3", "plant") resumed from its checkpoint (its log
    says so)."""
    logs = os.path.join(run_dir, "logs")
    for name in sorted(os.listdir(logs)) if os.path.isdir(logs) else []:
        if name.startswith(f"{process}.restart"):
            with open(os.path.join(logs, name), encoding="utf-8", errors="replace") as f:
                if line in f.read():
                    return True
    return False


APPLIED_LINE = re.compile(r"vessel (\d+): commands refused \d+ \(.*\); saturated \d+ of (\d+) applied")


def _unheard_by_restarted_plant(run_dir, vessel_ids):
    """The vessels from which the last restart of the plant applied no command (its log's summary
    at its end, `vessel i: ... of N applied`): a vessel whose commands never reached the new plant.
    None: no restart log with that summary."""
    logs = os.path.join(run_dir, "logs")
    restarts = sorted(n for n in (os.listdir(logs) if os.path.isdir(logs) else []) if n.startswith("plant.restart"))
    if not restarts:
        return None
    with open(os.path.join(logs, restarts[-1]), encoding="utf-8", errors="replace") as f:
        applied = {int(v): int(n) for v, n in APPLIED_LINE.findall(f.read())}
    if not applied:
        return None
    return sorted(v for v in vessel_ids if applied.get(v, 0) == 0)
