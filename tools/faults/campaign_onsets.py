"""When a case's faults truly started, from the records of whoever made them (DIR/faults/*.jsonl,
harness/fault_record.hpp): the plant (sensor and actuator faults, network faults on its links), each
vessel (network faults on its outgoing links, at its mission time) and the launcher (process faults:
the CLOCK_MONOTONIC instant of its signal, mapped to mission time with the gateway's status records,
gateway_status.jsonl). A fault that no process recorded has no start (None): the rules that need it
fail."""

import glob
import json
import math
import os

FAULT_RECORD_DIR = "faults"
STATUS_FILE = "gateway_status.jsonl"
_SAME_START_S = 1e-9


def _json_lines(path):
    out = []
    try:
        with open(path, encoding="utf-8") as f:
            for line in f:
                try:
                    record = json.loads(line)
                except ValueError:
                    continue  # a line cut short by a kill
                if isinstance(record, dict):
                    out.append(record)
    except OSError:
        pass
    return out


def _finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def mission_start_before(status, t_monotonic):
    """The mission's start on CLOCK_MONOTONIC by the last of the gateway's status records written
    before t_monotonic: its t_monotonic_s - mission_time_s. Not the earliest of all: a plant that
    stalled pauses the water, and mission time with it, so only the latest record knows where
    mission time stood. The gateway's truth arrives a little after the plant's time, so the start
    it gives is a little late and the fault's start a little early: a latency measured from it errs
    long, by a tick or so, never short. None without such a record."""
    before = [r for r in status if _finite(r.get("t_monotonic_s")) and _finite(r.get("mission_time_s"))
              and r["t_monotonic_s"] <= t_monotonic]
    if not before:
        return None
    last = max(before, key=lambda r: r["t_monotonic_s"])
    return last["t_monotonic_s"] - last["mission_time_s"]


def _mission_time(record, status):
    """The record's mission time: the launcher's signal instant on the gateway's mission clock
    (else the launcher's own estimate); any other process records its mission time itself."""
    if record.get("process") == "launcher" and _finite(record.get("t_monotonic_s")):
        t0 = mission_start_before(status, record["t_monotonic_s"])
        if t0 is not None:
            return record["t_monotonic_s"] - t0
    value = record.get("mission_time_s")
    return float(value) if _finite(value) else None


def read_fault_records(run_dir):
    """Every record of DIR/faults/*.jsonl with its mission time (`t_s`)."""
    status = _json_lines(os.path.join(run_dir, STATUS_FILE))
    out = []
    for path in sorted(glob.glob(os.path.join(run_dir, FAULT_RECORD_DIR, "*.jsonl"))):
        for record in _json_lines(path):
            t = _mission_time(record, status)
            if t is not None:
                out.append({**record, "t_s": t})
    return out


def _same_fault(record, fault):
    return (record.get("kind") == fault.get("kind") and _finite(record.get("start_s"))
            and abs(float(record["start_s"]) - float(fault.get("start_s", 0.0))) < _SAME_START_S
            and int(record.get("vessel") or 0) == int(fault.get("vessel") or 0))


def fault_start(records, fault):
    """The earliest recorded start of one fault of the case (a scenario `faults:` entry), None if
    no process recorded it; with the process that recorded it."""
    starts = [r for r in records if r.get("event") == "start" and _same_fault(r, fault)]
    if not starts:
        return None, None
    first = min(starts, key=lambda r: r["t_s"])
    return first["t_s"], first.get("process")


def case_fault_start(run_dir, case):
    """(the earliest true start of the case's faults, its maker, the faults with no record); the
    start None if a fault has no record (or the case has no fault)."""
    records = read_fault_records(run_dir)
    found, missing = [], []
    for f in case["faults"]:
        t, process = fault_start(records, f)
        (found if t is not None else missing).append((t, process, f))
    if missing or not found:
        return None, None, [f"{f.get('kind')} at {f.get('start_s')} s" for _, _, f in missing]
    t, process, _ = min(found, key=lambda e: e[0])
    return t, process, []
