"""Sweeps of a campaign: the sweep: map checked, $x put in place ("$x" alone the number, arithmetic
of numbers its value: ast, never eval), `vessels:`/`count:` expanded, the faults a value makes
empty left out, and one sweep point as a case of its own."""

import ast
import operator
import os

from campaign_common import PROBABILITY_KINDS, SWEEP_KEYS, SWEEP_VAR, CampaignError, _is_number, _short, value_text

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
