"""The campaign file (format: campaign.py) loaded and checked, every case's scenario written, and the
fault windows a case is judged on."""

import os

import yaml

from campaign_common import (CASE_KEYS, CLOCKS, DETECT_MODES, FAILSAFE_THRUSTS, NETWORKS, SWEEP_VAR, VERDICT_KEYS,
                             CampaignError, _is_number, _short, value_text)
from campaign_sweep import _check_sweep, _variables, expand_faults, sweep_point

def _read_campaign_doc(path):
    """The campaign file's top-level map, its keys checked; (doc, the base scenario's absolute path)."""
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
    if not isinstance(doc["cases"], list) or not doc["cases"]:
        raise CampaignError(f"{path}: cases: not a non-empty list")
    return doc, scenario


def _check_case_keys(where, case, names):
    """A case's keys, name (unique among names, then added) and faults list."""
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


def _plain_case(where, case):
    """An ordinary case (no sweep), its faults expanded and checked."""
    for text, at in _variables(case):
        raise CampaignError(f"{where}.{at}: {SWEEP_VAR} outside a sweep (the value {_short(text)}); "
                            f"allowed: {SWEEP_VAR} only in a case with a sweep: map")
    faults, left_out = expand_faults(where, case["faults"])
    plain = {**case, "faults": faults, "left_out": left_out, "dir": case["name"]}
    _check_case(where, plain)
    return plain


def _sweep_points(where, case):
    """A sweep case: (its points, each checked, and its `sweeps` entry)."""
    sweep = _check_sweep(where, case)
    points = []
    for value in sweep["values"]:
        try:
            point = sweep_point(where, case, value)
            _check_case(where, point)
        except CampaignError as e:
            raise CampaignError(f"{e} (sweep case {case['name']}, x = {value_text(value)})") from None
        points.append(point)
    return points, {**sweep, "case": case["name"], "points": [p["name"] for p in points]}


def load_campaign(path):
    """The campaign of the file: name, scenario (absolute), fault_seed, cases (the ordinary cases and
    every sweep point, in file order; each with `dir`, its folder under DIR, and a point also with
    `sweep` and `sweep_value`) and sweeps (per sweep case: case, parameter, unit, values, points)."""
    doc, scenario = _read_campaign_doc(path)
    names = set()
    out, sweeps = [], []
    for k, case in enumerate(doc["cases"]):
        where = f"{path}: cases[{k}]"
        _check_case_keys(where, case, names)
        if "sweep" not in case:
            out.append(_plain_case(where, case))
            continue
        points, sweep = _sweep_points(where, case)
        sweeps.append(sweep)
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
