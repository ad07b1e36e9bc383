"""The process faults of the scenario's timeline, applied by the launcher at mission time (the
gateway's status channel, gateway_status.MissionClock): SIGKILL a vessel or the plant and start
it again (each resumes from its checkpoint), SIGSTOP and SIGCONT a vessel or the plant, SIGKILL
the gateway and start it again with --rejoin (it resumes the mission from its journal).

Each event applied is recorded in DIR/faults/launcher.jsonl (the format of harness/fault_record.hpp):
{"process": "launcher", "kind", "start_s", "vessel", "event": "start"|"end", "action",
"mission_time_s": the launcher's estimate, "t_monotonic_s": CLOCK_MONOTONIC just before the signal}.
The campaign maps t_monotonic_s to mission time with the gateway's status records."""

import json
import signal
import sys
import time

from launcher.fleet import FleetChild

KILL_KINDS = ("kill_vessel", "kill_plant", "stop_gateway")
FREEZE_KINDS = ("freeze_vessel", "freeze_plant")


class ProcessFaults:
    """The timeline's events, (mission time, action, fault) in time order, popped when due."""

    def __init__(self, faults, record_path=None):
        self.record_path = record_path  # None: no record
        self.events = []  # (mission time, action, fault)
        for f in faults:
            if f["kind"] in KILL_KINDS:
                self.events.append((float(f["start_s"]), "kill", f))
                if f["end_s"] is not None:
                    self.events.append((float(f["end_s"]), "restart", f))
            elif f["kind"] in FREEZE_KINDS:
                self.events.append((float(f["start_s"]), "freeze", f))
                self.events.append((float(f["end_s"]), "thaw", f))
        self.events.sort(key=lambda e: e[0])
        self.restarts = {}

    def due(self, mission_time):
        """Pop and return the events due at mission_time (none before the mission: None)."""
        if mission_time is None:
            return []
        ready = [e for e in self.events if e[0] <= mission_time]
        self.events = [e for e in self.events if e[0] > mission_time]
        return ready

    def record(self, event, mission_time, t_monotonic):
        """One line of launcher.jsonl for an event applied (the run goes on if it cannot be written)."""
        if self.record_path is None:
            return
        _, action, f = event
        line = {"process": "launcher", "kind": f["kind"], "start_s": float(f["start_s"]),
                "vessel": int(f.get("vessel") or 0), "event": "start" if action in ("kill", "freeze") else "end",
                "action": action, "mission_time_s": mission_time, "t_monotonic_s": t_monotonic}
        try:
            with open(self.record_path, "a", encoding="utf-8") as out:
                out.write(json.dumps(line) + "\n")
        except OSError as e:
            print(f"flotilla run: cannot record the fault in {self.record_path}: {e.strerror}", file=sys.stderr)


def _target(fault):
    return ("plant" if fault["kind"] in ("freeze_plant", "kill_plant") else
            "gateway" if fault["kind"] == "stop_gateway" else f"vessel {fault['vessel']}")


def _restart(target, pool, children, fleet, faults):
    """Start the target again with its last command line (the gateway with --rejoin), its log
    <role>.restart<n>.log."""
    old = [c for c in pool if c.label == target][-1]
    n = faults.restarts[target] = faults.restarts.get(target, 0) + 1
    log = old.log.split(".restart")[0].removesuffix(".log") + f".restart{n}.log"
    if target == "gateway":
        argv = old.argv + ([] if "--rejoin" in old.argv else ["--rejoin"])
        c = FleetChild(old.role, old.vessel_id, argv, log)
        c.start(tee=True)
        children.append(c)
        return
    argv = list(old.argv)
    if "--record" in argv:  # each life of a vessel has its own tick record
        k = argv.index("--record") + 1
        argv[k] = argv[k].split(".restart")[0].removesuffix(".flrc") + f".restart{n}.flrc"
    c = FleetChild(old.role, old.vessel_id, argv, log)
    c.start(tee=False)
    children.insert(len(children) - 1, c)  # before the gateway, which stays last
    fleet.append(c)


def apply_process_fault(event, children, fleet, faults, clock=None):
    """Apply one event of the timeline. children[-1] is always the current gateway; a restarted
    gateway is appended (and teed like the first), a restarted plant or vessel goes before it.
    clock: the launcher's MissionClock, for the record of when it was applied."""
    t, action, f = event
    now = time.monotonic()
    faults.record(event, clock.mission_time(now) if clock is not None else None, now)
    target = _target(f)
    pool = children if target == "gateway" else fleet
    current = [c for c in pool if c.label == target and c.returncode is None]
    print(f"flotilla run: fault at t = {t:g} s: {action} {target}", file=sys.stderr, flush=True)
    if action == "kill":
        for c in current:
            c.killed_by_fault = True
            c.signal(signal.SIGKILL)
    elif action == "restart":
        _restart(target, pool, children, fleet, faults)
    elif action in ("freeze", "thaw"):
        for c in current:
            c.frozen = action == "freeze"
            c.signal(signal.SIGSTOP if action == "freeze" else signal.SIGCONT)
