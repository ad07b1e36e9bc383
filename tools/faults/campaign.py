#!/usr/bin/python3
"""Fault campaigns for `tools/flotilla faults`: the campaign file (with its sweeps), the figures of
one case from its run directory, the verdict against the case's rules and the survival envelope of
each sweep. Standard library and python3-yaml.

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
          max_transitions_per_vessel_per_s: 1.0  # no vessel changed mode more often than this (modes.csv,
                                               # from the first fault's start to the last one's end)
        # always, with no key: no vessel lost (metrics.json lost_vessels, else a non-finite state in
        # trajectory.csv)

Sweeps. A case with a `sweep:` map runs once per value, each run a case of its own named
`<case>@<value>` in DIR/<case>/x=<value>/ (value written compactly: 0.1, 10):
      - name: plant_link_loss
        duration_s: 70
        sweep:
          parameter: loss probability on the plant's links   # the axis label (required)
          unit: ""                                            # optional, for labels
          values: [0, 0.1, 0.2, 0.3]                          # required: numbers, increasing
        faults:
          - {kind: loss, start_s: 20, end_s: 40, links: [...], params: {probability: $x}}
        verdict: {min_separation_m: 1.0}
Every string of the case's faults, set and verdict that holds `$x` has the value put in its place;
"$x" alone becomes the number, and a string that is then arithmetic of numbers (+ - * / and
parentheses, "20 + $x") becomes its value. `$x` outside a sweep case is refused. A fault entry
may list `vessels: [1, 2, 3, 4]` with `count: N` (a number or "$x", default all): it stands for
one entry per vessel (`vessel: k`, the other keys copied) for the first N vessels listed, in any
case. A fault the point's value makes empty is left out of that point (which is then the
baseline), but its window is still the one the point is judged on: end_s <= start_s, a count of
0, a `probability` of 0 (loss, duplicate, reorder) or a delay of 0 +- 0 ms. The envelope of a
sweep is its largest value that passed with every smaller value (envelope.json, envelope.md).

Figures of a case: min_separation_m, max_error_during_fault_m, max_error_after_fault_m,
max_error_after_convergence_m, recovery_time_s (last fault end to the error staying under
max_error_after_fault_m), detection_latency_s and back_to_nominal_s (worst watcher),
mode_timeline (modes.csv rows); obstacle_time_s (the shortest, over the watchers, span of
the fault with a silent neighbour kept as an obstacle); in namespaces, network_packets, network_dropped and
network_drop_ratio (nftables' counters on the faulted links, network.json); mission_left (transitions
with the reason "no mission" before the end), gateway_rejoins and truth_samples_missing (metrics.json);
transitions_per_vessel_per_s (the worst vessel's mode transitions in [first fault start, last fault
end], per second of that window; the whole run without faults); lost_vessels (a list of {vessel,
t_s, cause}). A non-finite (NaN) tracking error or distance is a figure of its own (NaN), never
taken as small: the rules on it fail.
"""

import ast
import csv
import json
import math
import operator
import os

import yaml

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
# The launcher applies process faults on its estimate of mission time (the gateway's status lines,
# polled every 50 ms), while modes.csv is stamped with the vessels' sensor time: the two agree
# within this.
CLOCK_TOLERANCE_S = 0.1
# A vessel's state in trajectory.csv: a non-finite one means the vessel is lost.
STATE_COLUMNS = ("x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps")
TRAJECTORY_LOST_CAUSE = "non-finite state in trajectory.csv"


class CampaignError(Exception):
    """A campaign file that cannot be run: the message names the file and the key."""


def load_campaign(path):
    """The campaign of the file: name, scenario (absolute), fault_seed, cases (the ordinary cases and
    every sweep point, in file order; each with `dir`, its folder under DIR, and a point also with
    `sweep` and `sweep_value`) and sweeps (per sweep case: case, parameter, unit, values, points)."""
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
    out, sweeps = [], []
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
        if not isinstance(case["name"], str) or not case["name"] or "/" in case["name"] or "@" in case["name"]:
            raise CampaignError(f"{where}.name: {case['name']!r}; allowed: a non-empty string without / or @")
        if case["name"] in names:
            raise CampaignError(f"{where}.name: {case['name']} is used twice")
        names.add(case["name"])
        if not isinstance(case["faults"], list):
            raise CampaignError(f"{where}.faults: not a list")
        if "sweep" not in case:
            for text, at in _variables(case):
                raise CampaignError(f"{where}.{at}: {SWEEP_VAR} outside a sweep (the value {_short(text)}); "
                                    f"allowed: {SWEEP_VAR} only in a case with a sweep: map")
            faults, left_out = expand_faults(where, case["faults"])
            plain = {**case, "faults": faults, "left_out": left_out, "dir": case["name"]}
            _check_case(where, plain)
            out.append(plain)
            continue
        sweep = _check_sweep(where, case)
        points = []
        for value in sweep["values"]:
            try:
                point = sweep_point(where, case, value)
                _check_case(where, point)
            except CampaignError as e:
                raise CampaignError(f"{e} (sweep case {case['name']}, x = {value_text(value)})") from None
            points.append(point)
        sweeps.append({**sweep, "case": case["name"], "points": [p["name"] for p in points]})
        out += points
    return {"name": str(doc["name"]), "scenario": scenario, "fault_seed": doc.get("fault_seed"), "cases": out,
            "sweeps": sweeps}


def _check_case(where, case):
    """The values of one case (an ordinary one, or a sweep point after substitution)."""
    if not _is_number(case["duration_s"]) or not 0 < case["duration_s"] <= 3600:
        raise CampaignError(f"{where}.duration_s: {case['duration_s']!r}; allowed: a number in (0, 3600]")
    if case.get("clock", "realtime") not in CLOCKS:
        raise CampaignError(f"{where}.clock: {case['clock']!r}; allowed: {', '.join(CLOCKS)}")
    if case.get("network", "loopback") not in NETWORKS:
        raise CampaignError(f"{where}.network: {case['network']!r}; allowed: {', '.join(NETWORKS)}")
    sets = case.get("set", {})
    if not isinstance(sets, dict) or not all(isinstance(k, str) and isinstance(v, (str, int, float, bool))
                                             for k, v in sets.items()):
        raise CampaignError(f"{where}.set: not a map of dotted scenario keys to single values")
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
        elif not _is_number(value) or value < 0:
            raise CampaignError(f"{where}.verdict.{key}: {value!r}; allowed: a number >= 0")


def _is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _short(x):
    return repr(x) if len(repr(x)) <= 40 else repr(x)[:37] + "..."


def value_text(value):
    """A sweep value written compactly, for names and folders: 0.1 -> "0.1", 10.0 -> "10"."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def _check_sweep(where, case):
    """The case's sweep: map, its keys and values checked."""
    sweep = case["sweep"]
    if not isinstance(sweep, dict):
        raise CampaignError(f"{where}.sweep: not a map (sweep case {case['name']})")
    unknown = set(sweep) - SWEEP_KEYS
    if unknown:
        raise CampaignError(f"{where}.sweep.{sorted(unknown)[0]}: unknown key; allowed: "
                            f"{', '.join(sorted(SWEEP_KEYS))} (sweep case {case['name']})")
    for key in ("parameter", "values"):
        if key not in sweep:
            raise CampaignError(f"{where}.sweep.{key}: missing required key (sweep case {case['name']})")
    if not isinstance(sweep["parameter"], str) or not sweep["parameter"].strip():
        raise CampaignError(f"{where}.sweep.parameter: {sweep['parameter']!r}; allowed: a non-empty string "
                            f"(sweep case {case['name']})")
    unit = sweep.get("unit", "")
    if unit is None:
        unit = ""
    if not isinstance(unit, str):
        raise CampaignError(f"{where}.sweep.unit: {unit!r}; allowed: a string (sweep case {case['name']})")
    values = sweep["values"]
    if not isinstance(values, list) or not values or not all(_is_number(v) for v in values):
        raise CampaignError(f"{where}.sweep.values: {_short(values)}; allowed: a non-empty list of finite numbers "
                            f"(sweep case {case['name']})")
    for a, b in zip(values, values[1:]):
        if not b > a:
            raise CampaignError(f"{where}.sweep.values: {_short(values)} is not increasing ({value_text(a)} then "
                                f"{value_text(b)}); allowed: numbers in increasing order (sweep case {case['name']})")
    if len({value_text(v) for v in values}) != len(values):
        raise CampaignError(f"{where}.sweep.values: {_short(values)}: two values have one name; allowed: distinct "
                            f"values (sweep case {case['name']})")
    return {"parameter": sweep["parameter"], "unit": unit, "values": list(values)}


def _variables(case):
    """(string, dotted key) of every string in the case's faults, set and verdict that holds $x."""
    found = []

    def walk(obj, at):
        if isinstance(obj, str):
            if SWEEP_VAR in obj:
                found.append((obj, at))
        elif isinstance(obj, dict):
            for k, v in obj.items():
                walk(v, f"{at}.{k}")
        elif isinstance(obj, list):
            for i, v in enumerate(obj):
                walk(v, f"{at}[{i}]")

    for key in ("faults", "set", "verdict"):
        if key in case:
            walk(case[key], key)
    return found


_OPERATORS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}


def arithmetic(text):
    """The value of text if it is arithmetic of numbers (+ - * / and parentheses), else None
    (ast, restricted to numbers, BinOp and UnaryOp: no eval). Raises ZeroDivisionError."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError):
        return None

    def value(node):
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            return node.value
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](value(node.operand))
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](value(node.left), value(node.right))
        raise ValueError("not arithmetic")

    try:
        return value(tree.body)
    except (ValueError, OverflowError):
        return None


def substitute(obj, value, where="", at=""):
    """obj with the sweep value put in place of $x in every string: "$x" alone becomes the value,
    a string that is then arithmetic becomes its number, any other stays a string."""
    if isinstance(obj, str):
        if SWEEP_VAR not in obj:
            return obj
        if obj.strip() == SWEEP_VAR:
            return value
        text = obj.replace(SWEEP_VAR, value_text(value))
        try:
            number = arithmetic(text)
        except ZeroDivisionError:
            raise CampaignError(f"{where}.{at}: {obj!r} is {text!r}, a division by zero; allowed: "
                                f"arithmetic with a non-zero divisor") from None
        return text if number is None else number
    if isinstance(obj, dict):
        return {k: substitute(v, value, where, f"{at}.{k}" if at else str(k)) for k, v in obj.items()}
    if isinstance(obj, list):
        return [substitute(v, value, where, f"{at}[{i}]") for i, v in enumerate(obj)]
    return obj


def expand_faults(where, faults):
    """(faults, left_out): each entry with `vessels: [...]` (and `count: N`, default all) turned into
    one entry per vessel of the first N listed, `vessel: k` in the place of `vessels`; left_out
    holds an entry whose count is 0 (without vessels and count: its window still counts)."""
    out, left_out = [], []
    for i, entry in enumerate(faults):
        if not isinstance(entry, dict) or ("vessels" not in entry and "count" not in entry):
            out.append(entry)  # the loader judges it
            continue
        at = f"{where}.faults[{i}]"
        if "vessels" not in entry:
            raise CampaignError(f"{at}.count: without vessels; allowed: count with a vessels: list")
        if "vessel" in entry:
            raise CampaignError(f"{at}.vessels: with vessel; allowed: one of vessel and vessels")
        vessels = entry["vessels"]
        if not isinstance(vessels, list) or not vessels or \
                not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in vessels) or \
                len(set(vessels)) != len(vessels):
            raise CampaignError(f"{at}.vessels: {_short(vessels)}; allowed: a non-empty list of distinct vessel ids")
        count = entry.get("count", len(vessels))
        if not _is_number(count) or count != int(count) or not 0 <= count <= len(vessels):
            raise CampaignError(f"{at}.count: {_short(count)}; allowed: a whole number in [0, {len(vessels)}] "
                                f"(the vessels listed)")
        count = int(count)
        rest = [(k, v) for k, v in entry.items() if k != "count"]
        if count == 0:
            left_out.append({k: v for k, v in rest if k != "vessels"})
        for vessel in vessels[:count]:
            out.append({("vessel" if k == "vessels" else k): (vessel if k == "vessels" else v) for k, v in rest})
    return out, left_out


def empty_fault(entry):
    """True for a fault that does nothing: end_s <= start_s, a probability of 0 (loss, duplicate,
    reorder) or a delay of 0 +- 0 ms."""
    if not isinstance(entry, dict):
        return False
    start, end = entry.get("start_s", 0), entry.get("end_s")
    if _is_number(start) and _is_number(end) and end <= start:
        return True
    params = entry.get("params")
    if not isinstance(params, dict):
        return False
    kind = entry.get("kind")
    if kind in PROBABILITY_KINDS and _is_number(params.get("probability")) and params["probability"] == 0:
        return True
    if kind == "delay" and _is_number(params.get("delay_ms")) and params["delay_ms"] == 0 and \
            _is_number(params.get("jitter_ms", 0)) and params.get("jitter_ms", 0) == 0:
        return True
    return False


def sweep_point(where, case, value):
    """The case at one value of its sweep, as a case of its own: $x substituted, `vessels:` expanded,
    the faults the value makes empty left out (kept in `left_out` for their windows)."""
    name = f"{case['name']}@{value_text(value)}"
    point = {k: v for k, v in case.items() if k != "sweep"}
    for key in ("faults", "set", "verdict"):
        if key in point:
            point[key] = substitute(point[key], value, where, key)
    faults, left_out = expand_faults(where, point["faults"])
    point["faults"] = [f for f in faults if not empty_fault(f)]
    point["left_out"] = left_out + [f for f in faults if empty_fault(f)]
    point.update(name=name, dir=os.path.join(case["name"], f"x={value_text(value)}"), sweep=case["name"],
                 sweep_value=value)
    return point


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
    """(kind, start, end) of each fault of the case (end: the run's end if absent), and of each fault
    a sweep point left out (so that the point is judged on the windows of the other points)."""
    return [(w["kind"], w["start_s"], w["end_s"]) for w in fault_window_records(case)]


def fault_window_records(case):
    """fault_windows as {kind, start_s, end_s}, with left_out: true on a fault the point left out."""
    out = []
    for f, left in [(f, False) for f in case["faults"]] + [(f, True) for f in case.get("left_out", [])]:
        start = float(f.get("start_s", 0.0))
        end = max(start, float(f.get("end_s", case["duration_s"])))
        out.append({"kind": f.get("kind"), "start_s": start, "end_s": end, **({"left_out": True} if left else {})})
    return out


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
    """The worst vessel's mode transitions with t in [start_s, end_s], per second of that window (0 or
    inf for a window of no length, as it has no transition or has one). The return to waiting as
    the mission stops is not counted (it is the mission's end, not the link's)."""
    counts = {v: 0 for v in vessel_ids}
    for m in modes:
        if m.get("to") == "waiting" and m.get("reason", 0) & NO_MISSION:
            continue
        if start_s <= m["t_s"] <= end_s:
            counts[m["vessel"]] = counts.get(m["vessel"], 0) + 1
    worst = max(counts.values(), default=0)
    if end_s - start_s <= 0:
        return 0.0 if worst == 0 else math.inf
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
    separation = metrics.get("min_pairwise_distance_m")
    if not _is_number(separation) and errors:
        # null in metrics.json: not finite (a diverged run); the trajectory's samples say which
        distances = [d for _, d in errors.values()]
        separation = math.nan if any(math.isnan(d) for d in distances) else min(distances)
    # the transitions' window: the faults' span, the whole run without a fault
    span = (first_start, last_end) if windows else (0.0, float(case["duration_s"]))
    fig = {
        "min_separation_m": separation,
        "max_error_during_fault_m": _max_or_none(e for t, (e, _) in errors.items()
                                                 if any(s <= t < e_ for _, s, e_ in windows) and t >= converged),
        "max_error_after_fault_m": _max_or_none(e for t, (e, _) in errors.items() if t >= last_end),
        "max_error_after_convergence_m": _max_or_none(e for t, (e, _) in errors.items() if t >= converged),
        "recovery_time_s": None,
        "detection_latency_s": None,
        "back_to_nominal_s": None,
        "mode_timeline": modes,
        "fault_windows": records,
        "transitions_per_vessel_per_s": transitions_rate(modes, vessel_ids, *span),
        "lost_vessels": lost_vessels(run_dir, metrics),
    }
    bound = verdict.get("max_error_after_fault_m")
    if bound is not None and last_end < case["duration_s"]:
        # from the fault's end to the last sample above the bound (never: still above at the end);
        # a NaN error is above any bound
        late = [t for t, (e, _) in errors.items() if t >= last_end and not e <= bound]
        if not any(t >= last_end for t in errors):
            fig["recovery_time_s"] = None  # no sample after the fault (a run cut short): not seen back
        elif not late:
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
        fig["failsafe_thrust_n"] = _max_or_none(_max_thrust(run_dir, v, first_start, last_end, FAILSAFE_MARGIN_S)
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
    time, by default) until end_s; NaN if one was not finite."""
    worst = 0.0
    for t, rows in _trajectory(run_dir).items():
        for r in rows:
            if r["vessel"] == vessel and start_s + margin_s <= t < end_s:
                taus = [abs(r.get(k, math.nan)) for k in ("tau_x_n", "tau_y_n", "tau_n_nm")]
                worst = math.nan if math.isnan(worst) or any(math.isnan(x) for x in taus) else max(worst, *taus)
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
    """[(rule, value, limit, ok)] of the case's verdict rules, the first always: no vessel lost. A
    NaN figure fails its rule (every comparison with it is false)."""
    v = case["verdict"]
    rows = []

    def rule(name, value, limit, ok):
        rows.append((name, value, limit, bool(ok) and value is not None))

    lost = fig.get("lost_vessels")
    rule(LOST_RULE, lost, 0, lost == [])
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
    if "max_transitions_per_vessel_per_s" in v:
        value = fig["transitions_per_vessel_per_s"]
        rule("mode transitions per vessel per s in the faults' span (worst vessel) <=", value,
             v["max_transitions_per_vessel_per_s"], value is not None and value <= v["max_transitions_per_vessel_per_s"])
    return rows


LOST_RULE = "vessels lost =="


def failure_reasons(result):
    """Why a case (a result of tools/flotilla faults) failed, in words: the rules that did not hold,
    a run that did not complete, figures that could not be read. Empty when it passed."""
    if result["pass"]:
        return []
    reasons = []
    if result.get("error"):
        reasons.append(f"no figures ({result['error']})")
    if not result.get("run_completed", True):
        reasons.append(f"the fleet run did not complete (exit {result['run_exit_code']})")
    for name, value, limit, ok in result["rules"]:
        if not ok:
            reasons.append(f"{name} {_fmt(limit)}: {_fmt(value)}")
    return reasons or ["failed"]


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


def write_verdicts(out_dir, campaign_name, results):
    """verdicts.json (a list, per case: case, pass, figures, rules; a sweep point also sweep and
    sweep_value) and verdicts.md."""
    entries = []
    for r in results:
        point = {"sweep": r["sweep"], "sweep_value": r["sweep_value"]} if "sweep" in r else {}
        entries.append(_json_safe({"case": r["case"], **point, "pass": r["pass"], "run_exit_code": r["run_exit_code"],
                                   **{k: v for k, v in r["figures"].items()},
                                   "rules": [{"rule": n, "value": val, "limit": lim, "pass": ok}
                                             for n, val, lim, ok in r["rules"]],
                                   "failed_because": failure_reasons(r)}))
    with open(os.path.join(out_dir, "verdicts.json"), "w", encoding="utf-8") as f:
        json.dump(entries, f, indent=1)
    lines = [f"# Fault campaign `{campaign_name}`", "",
             "| case | verdict | min separation (m) | max error during fault (m) | max error after fault (m) "
             "| detection latency (s) | recovery time (s) | back to nominal (s) | lost vessels |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        f = r["figures"]
        lines.append(f"| {r['case']} | {'pass' if r['pass'] else '**FAIL**'} | {_fmt(f['min_separation_m'])} | "
                     f"{_fmt(f['max_error_during_fault_m'])} | {_fmt(f['max_error_after_fault_m'])} | "
                     f"{_fmt(f['detection_latency_s'])} | {_fmt(f['recovery_time_s'])} | {_fmt(f['back_to_nominal_s'])} | "
                     f"{format_lost(f.get('lost_vessels'))} |")
    for r in results:
        lines += ["", f"## {r['case']}: {'pass' if r['pass'] else 'FAIL'}", ""]
        if "sweep" in r:
            lines.append(f"- sweep {r['sweep']} at x = {value_text(r['sweep_value'])}")
        if not r["pass"]:
            lines.append("- failed because: " + "; ".join(failure_reasons(r)))
        for n, val, lim, ok in r["rules"]:
            lines.append(f"- {n} {_fmt(lim)}: {_fmt(val)} ({'pass' if ok else 'FAIL'})")
        if r["run_exit_code"] != 0:
            lines.append(f"- the fleet run exited {r['run_exit_code']} (see {r.get('dir', r['case'])}/logs; 1 with no "
                         f"process dead is the base scenario's checks.fleet)")
        timeline = ", ".join(f"{m['t_s']:.2f} s vessel {m['vessel']} {m['from']}->{m['to']}"
                             for m in r["figures"]["mode_timeline"])
        lines.append("- faults: " + ("; ".join(f"{w['kind']} [{w['start_s']:g}, {w['end_s']:g}) s"
                                                + (" (left out at this value)" if w.get("left_out") else "")
                                                for w in r["figures"]["fault_windows"]) or "none"))
        lines.append(f"- mode timeline: {timeline or 'no transition'}")
    with open(os.path.join(out_dir, "verdicts.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return entries


ENVELOPE_FIGURES = ("min_separation_m", "max_error_after_fault_m", "recovery_time_s", "lost_vessels")


def sweep_envelope(sweep, results):
    """The survival envelope of one sweep (a `sweeps` entry of load_campaign) from the results of its
    points that ran: envelope, the largest value that passed with every smaller value (None if the
    smallest failed); all_passed; first_failure {value, failed_because}; passed_above (values that
    passed above the first failure: the pass/fail pattern is not monotone); per value pass and the
    figures."""
    points = sorted((r for r in results if r.get("sweep") == sweep["case"]), key=lambda r: r["sweep_value"])
    envelope, first_failure = None, None
    for r in points:
        if not r["pass"]:
            first_failure = r
            break
        envelope = r["sweep_value"]
    passed_above = [r["sweep_value"] for r in points
                    if first_failure is not None and r["sweep_value"] > first_failure["sweep_value"] and r["pass"]]
    return {
        "case": sweep["case"], "parameter": sweep["parameter"], "unit": sweep.get("unit", ""),
        "values": [r["sweep_value"] for r in points],
        "pass": [bool(r["pass"]) for r in points],
        "envelope": envelope,
        "all_passed": bool(points) and first_failure is None,
        "first_failure": None if first_failure is None else {"value": first_failure["sweep_value"],
                                                             "failed_because": failure_reasons(first_failure)},
        "passed_above": passed_above,
        "points": [{"case": r["case"], "value": r["sweep_value"], "pass": bool(r["pass"]),
                    **{k: r["figures"].get(k) for k in ENVELOPE_FIGURES},
                    "failed_because": failure_reasons(r)} for r in points],
    }


def _with_unit(value, unit):
    return value_text(value) + (f" {unit}" if unit else "")


def envelope_value_text(entry):
    """The largest value survived, in words: "0.2", "0.5 (all passed)", "none (the smallest, 0, failed)"."""
    if not entry["values"]:
        return "none (no point ran)"
    if entry["envelope"] is None:
        return f"none (the smallest, {_with_unit(entry['values'][0], entry['unit'])}, failed)"
    text = _with_unit(entry["envelope"], entry["unit"])
    return text + " (all passed)" if entry["all_passed"] else text


def write_envelope(out_dir, campaign_name, sweeps, results):
    """envelope.json ({campaign, sweeps: [sweep_envelope of each]}, non-finite figures as null) and
    envelope.md; returns the document (figures as they are)."""
    doc = {"campaign": campaign_name, "sweeps": [sweep_envelope(s, results) for s in sweeps]}
    with open(os.path.join(out_dir, "envelope.json"), "w", encoding="utf-8") as f:
        json.dump(_json_safe(doc), f, indent=1)
    # the words from the figures as they are (a recovery that never came is "never", not null)
    lines = [f"# Survival envelope of the campaign `{campaign_name}`", "",
             "| sweep | parameter | values tried | largest value survived | first failing value | failed because |",
             "|---|---|---|---|---|---|"]
    for e in doc["sweeps"]:
        unit = f" ({e['unit']})" if e["unit"] else ""
        ff = e["first_failure"]
        failing = "-" if ff is None else value_text(ff["value"])
        if e["passed_above"]:
            failing += f" (but {', '.join(value_text(v) for v in e['passed_above'])} passed)"
        because = "-" if ff is None else "; ".join(ff["failed_because"])
        lines.append(f"| {e['case']} | {e['parameter']}{unit} | {', '.join(value_text(v) for v in e['values'])} | "
                     f"{envelope_value_text(e)} | {failing} | {because} |")
    for e in doc["sweeps"]:
        lines += ["", f"## {e['case']}: {e['parameter']}", "",
                  "| x | verdict | min separation (m) | max error after fault (m) | recovery time (s) | lost vessels |",
                  "|---|---|---|---|---|---|"]
        for p in e["points"]:
            lines.append(f"| {value_text(p['value'])} | {'pass' if p['pass'] else '**FAIL**'} | "
                         f"{_fmt(p['min_separation_m'])} | {_fmt(p['max_error_after_fault_m'])} | "
                         f"{_fmt(p['recovery_time_s'])} | {format_lost(p['lost_vessels'])} |")
    with open(os.path.join(out_dir, "envelope.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return doc
