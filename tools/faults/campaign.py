#!/usr/bin/python3
"""Fault campaigns for `tools/flotilla faults`: the campaign file, the figures of one case from
its run directory, and the verdict against the case's rules. Standard library and python3-yaml.

Campaign file (YAML):
    name: default
    scenario: ../paper.yaml          # relative to the campaign file
    fault_seed: 1                    # optional, fleet.fault_seed of every case
    cases:
      - name: random_loss_20
        duration_s: 60
        network: loopback            # optional; namespaces: one network namespace per process, the
                                     # network faults applied by nftables (tools/netns/README.md)
        clock: realtime              # optional; lockstep (deterministic) takes the plant's sensor
                                     # and actuator kinds but dropout (tools/README.md)
        set: {fleet.sensor_stale_action: hold_last_command}   # optional scenario overrides
        faults: [ ...entries of the scenario's `faults:` (common/config/README.md)... ]
        verdict:                     # every rule given must hold
          min_separation_m: 3.0                # over the whole run
          converged_after_s: 30                # "after convergence" starts here (default 30)
          max_error_after_convergence_m: 0.1   # max |p_i - p_di| from converged_after_s on
          max_error_after_fault_m: 0.05        # and back within this ...
          recovery_within_s: 20                # ... at most this long after the last fault ends
          detect_within_s: 0.5                 # a neighbour-lost degradation of the watchers ...
          back_within_s: 1.0                   # ... and their return to nominal after the fault
          watchers: [1, 3, 4]                  # vessels expected to detect (default: all)
          detect_mode: degraded                # or failsafe (own sensor stale), the mode to enter
          watchdog_zeroes_vessel: 3            # its applied thrust is 0 while it is dead
          resumes_from_checkpoint: 3           # its restart read its checkpoint
          plant_resumes_from_checkpoint: true  # a restarted plant resumed the water from its checkpoint
          failsafe_thrust: zero                # or held: the watchers' applied thrust in the fault
                                               # window (after 0.2 s), 0 or not (trajectory.csv)
          min_obstacle_time_s: 9               # each watcher kept a silent neighbour as an obstacle
                                               # (telemetry obstacle_count) this long in the fault
          min_drop_ratio: 0.17                 # namespaces: packets nftables dropped on the faulted
          max_drop_ratio: 0.23                 # links / packets sent on them, over the whole run
          keeps_mission: true                  # no vessel left its mission (mode reason "no mission")
                                               # before the end of the run
          gateway_rejoins: 1                   # the gateway restarted and rejoined this often, and its
                                               # record is whole (no truth sample missing)
Figures of a case: min_separation_m, max_error_during_fault_m, max_error_after_fault_m,
max_error_after_convergence_m, recovery_time_s (last fault end to the error staying under
max_error_after_fault_m), detection_latency_s and back_to_nominal_s (worst watcher),
mode_timeline (modes.csv rows); obstacle_time_s (the shortest, over the watchers, span of
the fault with a silent neighbour kept as an obstacle); in namespaces, network_packets, network_dropped and
network_drop_ratio (nftables' counters on the faulted links, network.json); mission_left (transitions
with the reason "no mission" before the end), gateway_rejoins and truth_samples_missing (metrics.json).
"""

import csv
import json
import math
import os

import yaml

CASE_KEYS = {"name", "duration_s", "network", "clock", "set", "faults", "verdict"}
FAILSAFE_THRUSTS = ("zero", "held")
FAILSAFE_MARGIN_S = 0.2  # sensor timeout (50 ms) plus the command's way to the plant, with room
NETWORKS = ("loopback", "namespaces")
CLOCKS = ("realtime", "lockstep")
VERDICT_KEYS = {"min_separation_m", "converged_after_s", "max_error_after_convergence_m", "max_error_after_fault_m",
                "recovery_within_s", "detect_within_s", "back_within_s", "watchers", "detect_mode",
                "watchdog_zeroes_vessel", "resumes_from_checkpoint", "min_drop_ratio", "max_drop_ratio",
                "min_obstacle_time_s", "plant_resumes_from_checkpoint", "failsafe_thrust", "keeps_mission",
                "gateway_rejoins"}
# The mode the watchers must enter, and its reason bit (firmware/README.md).
DETECT_MODES = {"degraded": 4, "failsafe": 2}  # neighbour lost, own sensor stale
NO_MISSION = 1  # the mode reason bit of a vessel without a running mission
WATCHDOG_MARGIN_S = 0.5  # the plant's watchdog (200 ms) plus one trajectory sample
# The launcher applies process faults on its estimate of mission time (the gateway's status lines,
# polled every 50 ms), while modes.csv is stamped with the vessels' sensor time: the two agree
# within this.
CLOCK_TOLERANCE_S = 0.1


class CampaignError(Exception):
    """A campaign file that cannot be run: the message names the file and the key."""


def load_campaign(path):
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f)
    except OSError as e:
        raise CampaignError(f"{path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise CampaignError(f"{path}: YAML syntax error: {e}") from None
    if not isinstance(doc, dict):
        raise CampaignError(f"{path}: not a map")
    unknown = set(doc) - {"name", "scenario", "fault_seed", "cases"}
    if unknown:
        raise CampaignError(f"{path}: {sorted(unknown)[0]}: unknown key; allowed: name, scenario, fault_seed, cases")
    for key in ("name", "scenario", "cases"):
        if key not in doc:
            raise CampaignError(f"{path}: {key}: missing required key")
    scenario = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), str(doc["scenario"])))
    if not os.path.isfile(scenario):
        raise CampaignError(f"{path}: scenario: {scenario} not found")
    cases = doc["cases"]
    if not isinstance(cases, list) or not cases:
        raise CampaignError(f"{path}: cases: not a non-empty list")
    names = set()
    for k, case in enumerate(cases):
        where = f"{path}: cases[{k}]"
        if not isinstance(case, dict):
            raise CampaignError(f"{where}: not a map")
        unknown = set(case) - CASE_KEYS
        if unknown:
            raise CampaignError(f"{where}.{sorted(unknown)[0]}: unknown key; allowed: {', '.join(sorted(CASE_KEYS))}")
        for key in ("name", "duration_s", "faults", "verdict"):
            if key not in case:
                raise CampaignError(f"{where}.{key}: missing required key")
        if case["name"] in names:
            raise CampaignError(f"{where}.name: {case['name']} is used twice")
        names.add(case["name"])
        if not isinstance(case["duration_s"], (int, float)) or not 0 < case["duration_s"] <= 3600:
            raise CampaignError(f"{where}.duration_s: {case['duration_s']!r}; allowed: a number in (0, 3600]")
        if case.get("clock", "realtime") not in CLOCKS:
            raise CampaignError(f"{where}.clock: {case['clock']!r}; allowed: {', '.join(CLOCKS)}")
        if case.get("network", "loopback") not in NETWORKS:
            raise CampaignError(f"{where}.network: {case['network']!r}; allowed: {', '.join(NETWORKS)}")
        sets = case.get("set", {})
        if not isinstance(sets, dict) or not all(isinstance(k, str) and isinstance(v, (str, int, float, bool))
                                                 for k, v in sets.items()):
            raise CampaignError(f"{where}.set: not a map of dotted scenario keys to single values")
        if not isinstance(case["faults"], list):
            raise CampaignError(f"{where}.faults: not a list")
        verdict = case["verdict"]
        if not isinstance(verdict, dict) or not verdict:
            raise CampaignError(f"{where}.verdict: not a non-empty map")
        unknown = set(verdict) - VERDICT_KEYS
        if unknown:
            raise CampaignError(f"{where}.verdict.{sorted(unknown)[0]}: unknown key; "
                                f"allowed: {', '.join(sorted(VERDICT_KEYS))}")
        for key, value in verdict.items():
            if key == "watchers":
                if not isinstance(value, list) or not all(isinstance(v, int) for v in value):
                    raise CampaignError(f"{where}.verdict.watchers: not a list of vessel ids")
            elif key == "detect_mode":
                if value not in DETECT_MODES:
                    raise CampaignError(f"{where}.verdict.detect_mode: {value!r}; allowed: {', '.join(DETECT_MODES)}")
            elif key == "failsafe_thrust":
                if value not in FAILSAFE_THRUSTS:
                    raise CampaignError(f"{where}.verdict.{key}: {value!r}; allowed: {', '.join(FAILSAFE_THRUSTS)}")
            elif key in ("plant_resumes_from_checkpoint", "keeps_mission"):
                if value is not True:
                    raise CampaignError(f"{where}.verdict.{key}: {value!r}; allowed: true")
            elif key in ("watchdog_zeroes_vessel", "resumes_from_checkpoint"):
                if not isinstance(value, int) or value < 1:
                    raise CampaignError(f"{where}.verdict.{key}: {value!r}; allowed: a vessel id")
            elif key == "gateway_rejoins":
                if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                    raise CampaignError(f"{where}.verdict.{key}: {value!r}; allowed: a whole number >= 1")
            elif not isinstance(value, (int, float)) or value < 0:
                raise CampaignError(f"{where}.verdict.{key}: {value!r}; allowed: a number >= 0")
    return {"name": str(doc["name"]), "scenario": scenario, "fault_seed": doc.get("fault_seed"), "cases": cases}


def write_case_scenario(base_scenario, case, fault_seed, path):
    """The base scenario with the case's faults appended (the loader validates them)."""
    with open(base_scenario, encoding="utf-8") as f:
        text = f.read()
    if "\nfaults:" in text:
        raise CampaignError(f"{base_scenario}: already has faults; a campaign's base scenario must have none")
    text += "\n# appended by tools/flotilla faults\n" + yaml.safe_dump({"faults": case["faults"]}, sort_keys=False)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    overrides = [f"duration_s={case['duration_s']}", f"fleet.network={case.get('network', 'loopback')}"]
    overrides += [f"{key}={str(value).lower() if isinstance(value, bool) else value}"
                  for key, value in case.get("set", {}).items()]
    if fault_seed is not None:
        overrides.append(f"fleet.fault_seed={fault_seed}")
    return overrides


def fault_windows(case):
    """(kind, start, end) of each fault of the case (end: the run's end if absent)."""
    return [(f.get("kind"), float(f.get("start_s", 0.0)), float(f.get("end_s", case["duration_s"])))
            for f in case["faults"]]


def read_errors(run_dir):
    """{t: (max tracking error over vessels, min pairwise distance)} from trajectory.csv."""
    rows = {}
    with open(os.path.join(run_dir, "trajectory.csv"), encoding="utf-8") as f:
        for r in csv.DictReader(f):
            rows.setdefault(float(r["t_s"]), []).append(r)
    out = {}
    for t, vessels in sorted(rows.items()):
        err = max(math.hypot(float(v["x_m"]) - float(v["x_d_m"]), float(v["y_m"]) - float(v["y_d_m"])) for v in vessels)
        pos = [(float(v["x_m"]), float(v["y_m"])) for v in vessels]
        dmin = min((math.hypot(a[0] - b[0], a[1] - b[1]) for i, a in enumerate(pos) for b in pos[i + 1:]), default=math.inf)
        out[t] = (err, dmin)
    return out


def read_modes(run_dir):
    with open(os.path.join(run_dir, "modes.csv"), encoding="utf-8") as f:
        return [{"t_s": float(r["t_s"]), "vessel": int(r["vessel"]), "from": r["from_mode"], "to": r["to_mode"],
                 "reason": int(r["reason"])} for r in csv.DictReader(f)]


def _max_or_none(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    return max(values) if values else None


def case_figures(case, run_dir, vessel_ids):
    """The figures of one case from its run directory."""
    verdict = case["verdict"]
    windows = fault_windows(case)
    first_start = min((w[1] for w in windows), default=0.0)
    last_end = max((w[2] for w in windows), default=0.0)
    errors = read_errors(run_dir)
    with open(os.path.join(run_dir, "metrics.json"), encoding="utf-8") as f:
        metrics = json.load(f)
    modes = read_modes(run_dir)
    converged = float(verdict.get("converged_after_s", 30.0))
    fig = {
        "min_separation_m": metrics.get("min_pairwise_distance_m"),
        "max_error_during_fault_m": _max_or_none(e for t, (e, _) in errors.items()
                                                 if any(s <= t < e_ for _, s, e_ in windows) and t >= converged),
        "max_error_after_fault_m": _max_or_none(e for t, (e, _) in errors.items() if t >= last_end),
        "max_error_after_convergence_m": _max_or_none(e for t, (e, _) in errors.items() if t >= converged),
        "recovery_time_s": None,
        "detection_latency_s": None,
        "back_to_nominal_s": None,
        "mode_timeline": modes,
        "fault_windows": [{"kind": k, "start_s": s, "end_s": e} for k, s, e in windows],
    }
    bound = verdict.get("max_error_after_fault_m")
    if bound is not None and last_end < case["duration_s"]:
        # from the fault's end to the last sample above the bound (never: still above at the end)
        late = [t for t, (e, _) in errors.items() if t >= last_end and e > bound]
        if not late:
            fig["recovery_time_s"] = 0.0
        elif max(late) >= max(errors):
            fig["recovery_time_s"] = math.inf
        else:
            fig["recovery_time_s"] = max(late) - last_end
    watchers = verdict.get("watchers", list(vessel_ids))
    mode = verdict.get("detect_mode", "degraded")
    if "detect_within_s" in verdict or "back_within_s" in verdict:
        detect, back = [], []
        for v in watchers:
            mine = [m for m in modes if m["vessel"] == v]
            d = [m["t_s"] for m in mine if m["to"] == mode and m["reason"] & DETECT_MODES[mode]
                 and m["t_s"] >= first_start - CLOCK_TOLERANCE_S]
            detect.append(max(0.0, d[0] - first_start) if d else math.inf)
            # The return after the detection. A vessel's mission time is its sensor's: while the
            # plant is frozen it stands still, and the plant catches up after, so a return can be
            # stamped before the fault's end on the launcher's clock (counted as 0).
            b = [m["t_s"] for m in mine if m["from"] == mode and m["to"] == "nominal" and d and m["t_s"] >= d[0]]
            back.append(max(0.0, b[0] - last_end) if b else math.inf)
        fig["detection_latency_s"] = max(detect) if detect else None
        fig["back_to_nominal_s"] = max(back) if back else None
    if "watchdog_zeroes_vessel" in verdict:
        fig["thrust_while_dead_n"] = _max_thrust(run_dir, verdict["watchdog_zeroes_vessel"], first_start,
                                                        last_end)
    if "resumes_from_checkpoint" in verdict:
        fig["resumed_from_checkpoint"] = _resumed(run_dir, f"vessel-{verdict['resumes_from_checkpoint']}")
    if verdict.get("plant_resumes_from_checkpoint"):
        fig["plant_resumed_from_checkpoint"] = _resumed(run_dir, "plant", "resumed from checkpoint")
    if "failsafe_thrust" in verdict:
        fig["failsafe_thrust_n"] = max(_max_thrust(run_dir, v, first_start, last_end, FAILSAFE_MARGIN_S)
                                       for v in watchers)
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


def _obstacle_time(run_dir, watchers, start_s, end_s):
    """The shortest, over the watchers, span from the first to the last telemetry sample within the
    fault (plus a second) that shows a silent neighbour kept as an obstacle (0: never)."""
    spans = {v: [] for v in watchers}
    with open(os.path.join(run_dir, "telemetry.csv"), newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            t, v = float(row["t_s"]), int(row["vessel"])
            if v in spans and start_s <= t <= end_s + 1.0 and int(row["obstacle_count"]) > 0:
                spans[v].append(t)
    return min((max(ts) - min(ts) if ts else 0.0) for ts in spans.values()) if spans else None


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
    time, by default) until end_s."""
    worst = 0.0
    with open(os.path.join(run_dir, "trajectory.csv"), encoding="utf-8") as f:
        for r in csv.DictReader(f):
            t = float(r["t_s"])
            if int(r["vessel"]) == vessel and start_s + margin_s <= t < end_s:
                worst = max(worst, abs(float(r["tau_x_n"])), abs(float(r["tau_y_n"])), abs(float(r["tau_n_nm"])))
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


def run_completed(run_dir, rc):
    """The case's run counts when it completed with no process dead (exit 1 may only be the base
    scenario's own checks.fleet, which a fault case is not judged by)."""
    if rc == 0:
        return True
    if rc != 1:
        return False
    try:
        with open(os.path.join(run_dir, "processes.json"), encoding="utf-8") as f:
            processes = json.load(f)
    except (OSError, ValueError):
        return False
    return all(p["status"] in ("exited", "killed by fault") for p in processes) and \
        all(p["exit_code"] in (0, 1) for p in processes if p["role"] == "gateway")


def judge(case, fig):
    """[(rule, value, limit, ok)] of the case's verdict rules."""
    v = case["verdict"]
    rows = []

    def rule(name, value, limit, ok):
        rows.append((name, value, limit, bool(ok) and value is not None))

    if "min_separation_m" in v:
        value = fig["min_separation_m"]
        rule("min_separation_m >=", value, v["min_separation_m"], value is not None and value >= v["min_separation_m"])
    if "max_error_after_convergence_m" in v:
        value = fig["max_error_after_convergence_m"]
        rule("max_error_after_convergence_m <=", value, v["max_error_after_convergence_m"],
             value is not None and value <= v["max_error_after_convergence_m"])
    if "recovery_within_s" in v:
        value = fig["recovery_time_s"]
        rule("recovery_time_s <=", value, v["recovery_within_s"], value is not None and value <= v["recovery_within_s"])
    if "detect_within_s" in v:
        value = fig["detection_latency_s"]
        rule("detection_latency_s <=", value, v["detect_within_s"], value is not None and value <= v["detect_within_s"])
    if "back_within_s" in v:
        value = fig["back_to_nominal_s"]
        rule("back_to_nominal_s <=", value, v["back_within_s"], value is not None and value <= v["back_within_s"])
    if "watchdog_zeroes_vessel" in v:
        value = fig["thrust_while_dead_n"]
        rule(f"thrust applied to vessel {v['watchdog_zeroes_vessel']} while dead ==", value, 0.0, value == 0.0)
    if "resumes_from_checkpoint" in v:
        value = fig["resumed_from_checkpoint"]
        rule(f"vessel {v['resumes_from_checkpoint']} resumed from its checkpoint", value, True, value is True)
    if "failsafe_thrust" in v:
        value = fig["failsafe_thrust_n"]
        held = v["failsafe_thrust"] == "held"
        rule(f"thrust applied in failsafe ({v['failsafe_thrust']}), max |tau|", value, v["failsafe_thrust"],
             value is not None and (value > 0.0 if held else value == 0.0))
    if v.get("plant_resumes_from_checkpoint"):
        value = fig["plant_resumed_from_checkpoint"]
        rule("the restarted plant resumed from its checkpoint", value, True, value is True)
    if "min_obstacle_time_s" in v:
        value = fig["obstacle_time_s"]
        rule("silent neighbour kept as an obstacle (s, every watcher) >=", value, v["min_obstacle_time_s"],
             value is not None and value >= v["min_obstacle_time_s"])
    for key, op in (("min_drop_ratio", ">="), ("max_drop_ratio", "<=")):
        if key in v:
            value = fig.get("network_drop_ratio")
            ok = value is not None and (value >= v[key] if op == ">=" else value <= v[key])
            rule(f"packets dropped by nftables / sent on the faulted links {op}", value, v[key], ok)
    if v.get("keeps_mission"):
        value = fig["mission_left"]
        rule("vessels that left their mission before the end ==", value, 0, value == 0)
    if "gateway_rejoins" in v:
        value = fig["gateway_rejoins"]
        rule("gateway rejoins ==", value, v["gateway_rejoins"], value == v["gateway_rejoins"])
        value = fig["truth_samples_missing"]
        rule("truth samples missing from the record ==", value, 0, value == 0)
    return rows


def _fmt(x):
    if x is None:
        return "-"
    if isinstance(x, float):
        return "never" if math.isinf(x) else f"{x:.3g}"
    return str(x)


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_json_safe(v) for v in x]
    return x


def write_verdicts(out_dir, campaign_name, results):
    """verdicts.json (a list, per case: case, pass, figures, rules) and verdicts.md."""
    entries = []
    for r in results:
        entries.append(_json_safe({"case": r["case"], "pass": r["pass"], "run_exit_code": r["run_exit_code"],
                                   **{k: v for k, v in r["figures"].items()},
                                   "rules": [{"rule": n, "value": val, "limit": lim, "pass": ok}
                                             for n, val, lim, ok in r["rules"]]}))
    with open(os.path.join(out_dir, "verdicts.json"), "w", encoding="utf-8") as f:
        json.dump(entries, f, indent=1)
    lines = [f"# Fault campaign `{campaign_name}`", "",
             "| case | verdict | min separation (m) | max error during fault (m) | max error after fault (m) "
             "| detection latency (s) | recovery time (s) | back to nominal (s) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in results:
        f = r["figures"]
        lines.append(f"| {r['case']} | {'pass' if r['pass'] else '**FAIL**'} | {_fmt(f['min_separation_m'])} | "
                     f"{_fmt(f['max_error_during_fault_m'])} | {_fmt(f['max_error_after_fault_m'])} | "
                     f"{_fmt(f['detection_latency_s'])} | {_fmt(f['recovery_time_s'])} | {_fmt(f['back_to_nominal_s'])} |")
    for r in results:
        lines += ["", f"## {r['case']}: {'pass' if r['pass'] else 'FAIL'}", ""]
        for n, val, lim, ok in r["rules"]:
            lines.append(f"- {n} {_fmt(lim)}: {_fmt(val)} ({'pass' if ok else 'FAIL'})")
        if r["run_exit_code"] != 0:
            lines.append(f"- the fleet run exited {r['run_exit_code']} (see {r['case']}/logs; 1 with no process "
                         f"dead is the base scenario's checks.fleet)")
        timeline = ", ".join(f"{m['t_s']:.2f} s vessel {m['vessel']} {m['from']}->{m['to']}"
                             for m in r["figures"]["mode_timeline"])
        lines.append("- faults: " + "; ".join(f"{w['kind']} [{w['start_s']:g}, {w['end_s']:g}) s"
                                               for w in r["figures"]["fault_windows"]))
        lines.append(f"- mode timeline: {timeline or 'no transition'}")
    with open(os.path.join(out_dir, "verdicts.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return entries
