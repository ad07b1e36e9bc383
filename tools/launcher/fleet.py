"""The fleet's OS processes: their command lines, starting each (its log, the gateway teed to the
console), its end and verdict, stopping them all (SIGTERM, then SIGKILL), processes.json."""

import os
import signal
import subprocess
import sys
import threading
import time

from launcher import discovery, paths, security, threads
from launcher.common import describe_end, run_err, signal_name, write_json

RUN_POLL_S = 0.05          # supervision period
RUN_STOP_GRACE_S = 5.0     # SIGTERM -> SIGKILL
STATUS_FILE = "gateway_status.jsonl"  # the gateway's --status-out, in DIR
STATUS_OPTION = "--status-out"
MCAP_FILE = "run.mcap"  # the gateway's --mcap recording, in DIR (a rejoined gateway's: run-2.mcap, ...)
# DIR/faults/<process>.jsonl: when each fault started and ended, as the process that made it saw it
# (harness/fault_record.hpp; the launcher's own process faults in launcher.jsonl)
FAULT_RECORD_DIR = "faults"

_PR_SET_PDEATHSIG = 1
_libc = None


def load_libc():
    """libc for prctl, once (None if it cannot be loaded: children then do not die with us)."""
    global _libc
    if _libc is None:
        try:
            import ctypes
            _libc = ctypes.CDLL(None, use_errno=True)
        except (OSError, ImportError):
            _libc = None
    return _libc


def _child_preexec(launcher_pid, fifo_priority=None):
    """In the forked child, before exec: die with the launcher (no orphans even if the
    launcher itself is SIGKILLed). Linux prctl(PR_SET_PDEATHSIG). With fifo_priority, SCHED_FIFO
    at it, for the program and every thread it makes (where not allowed it stays as it is; its
    thread list in processes.json shows which)."""
    if _libc is not None:
        _libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != launcher_pid:  # the launcher died before prctl took effect
        os._exit(127)
    if fifo_priority is not None:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(fifo_priority))
        except OSError:
            pass


class FleetChild:
    """One OS process of the fleet, its log and its verdict."""

    def __init__(self, role, vessel_id, argv, log_path):
        self.role = role
        self.vessel_id = vessel_id
        self.argv = argv
        self.log = log_path
        self.popen = None
        self.started_s = None
        self.ended_s = None
        self.ended_mono = None
        self.returncode = None
        self.died = False            # verdict reached: died (reported on stderr)
        self.stopped_by_launcher = None  # None, "SIGTERM" or "SIGKILL"
        self.stop_note = None
        self.tee_thread = None
        self.killed_by_fault = False  # SIGKILLed on purpose by the fault timeline
        self.frozen = False           # SIGSTOPped by the fault timeline
        self.max_rss_kib = None       # once reaped: peak resident memory, KiB (getrusage)
        self.cpu_s = None             # once reaped: user + system CPU time, s
        self.threads = None           # the last sample of its threads while it ran (threads.py)
        self.stop_signal = signal.SIGTERM  # how the launcher asks it to stop
        self.fifo_priority = None          # SCHED_FIFO from its start (a program that sets none itself)

    @property
    def label(self):
        return f"vessel {self.vessel_id}" if self.role == "vessel" else self.role

    @property
    def pid(self):
        return self.popen.pid if self.popen else None

    def start(self, tee):
        open(self.log, "wb").close()  # truncate; all writers below append (O_APPEND)
        log_f = open(self.log, "ab", buffering=0)
        try:
            self.popen = subprocess.Popen(
                self.argv, stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE if tee else log_f,
                stderr=log_f if tee else subprocess.STDOUT,
                close_fds=True, start_new_session=False,
                preexec_fn=lambda pid=os.getpid(), prio=self.fifo_priority: _child_preexec(pid, prio))
        finally:
            log_f.close()  # the child holds its own copy
        self.started_s = time.time()
        if tee:
            self.tee_thread = threading.Thread(target=self._tee, name=f"tee-{self.role}",
                                               daemon=True)
            self.tee_thread.start()

    def _tee(self):
        """Copy the child's stdout lines to its log and, live, to the console."""
        console = sys.stdout.buffer
        with open(self.log, "ab", buffering=0) as log_f:
            for line in iter(self.popen.stdout.readline, b""):
                log_f.write(line)
                if console is not None:
                    try:
                        console.write(line)
                        console.flush()
                    except (OSError, ValueError):  # console gone (closed pipe): keep logging
                        console = None
        self.popen.stdout.close()

    def poll(self, block=False):
        """True if the process ended just now (and has been reaped, with its resource usage:
        peak resident memory and CPU time, for processes.json). block: wait for it to end."""
        if self.returncode is not None:
            return False
        try:
            pid, status, usage = os.wait4(self.popen.pid, 0 if block else os.WNOHANG)
        except ChildProcessError:  # reaped elsewhere: only the exit code is known
            rc, usage = self.popen.poll() if not block else self.popen.wait(), None
            if rc is None:
                return False
        else:
            if pid == 0:
                return False
            rc = os.waitstatus_to_exitcode(status)
            self.popen.returncode = rc
        if usage is not None:
            self.max_rss_kib = int(usage.ru_maxrss)
            self.cpu_s = round(usage.ru_utime + usage.ru_stime, 3)
        self.returncode = rc
        self.ended_s = time.time()
        self.ended_mono = time.monotonic()
        return True

    def sample_threads(self):
        """Read the running process's threads (name, policy, priority, stack) from /proc."""
        if self.returncode is None and self.popen is not None:
            self.threads = threads.read_threads(self.popen.pid) or self.threads

    def signal(self, signum):
        if self.returncode is None:
            try:
                os.kill(self.popen.pid, signum)
            except ProcessLookupError:
                pass

    def status(self):
        if self.returncode is None:
            return "running"
        if self.killed_by_fault:
            return "killed by fault"
        return "died" if self.died else "exited"

    def record(self):
        rc = self.returncode
        return {
            "role": self.role, "vessel_id": self.vessel_id, "pid": self.pid, "argv": self.argv,
            "log": self.log,
            "started_s": round(self.started_s, 3) if self.started_s is not None else None,
            "ended_s": round(self.ended_s, 3) if self.ended_s is not None else None,
            "exit_code": rc if rc is not None and rc >= 0 else None,
            "signal": signal_name(-rc) if rc is not None and rc < 0 else None,
            "status": self.status(),
            "max_rss_kib": self.max_rss_kib,  # peak resident memory (getrusage), null while running
            "cpu_s": self.cpu_s,              # user + system CPU seconds, null while running
            "threads": self.threads,          # sampled while the mission ran, null if it never did
        }

    def last_words(self):
        """The last line of the child's log that says why it stopped (a refusal or an error), or ''."""
        try:
            with open(self.log, errors="replace") as f:
                lines = [line.strip() for line in f if line.strip()]
        except OSError:
            return ""
        refused = [line for line in lines if "refused" in line]  # ours, before Fast DDS's own log lines
        errors = [line for line in lines if "error" in line.lower()]
        return (refused or errors or lines or [""])[-1][:300]

    def report_death(self, why=None):
        self.died = True
        text = f"flotilla run: {self.label} (pid {self.pid}) died: {describe_end(self.returncode)}"
        words = self.last_words()
        print(text + (f" ({why})" if why else "") + (f": {words}" if words else ""), file=sys.stderr, flush=True)


def write_processes_json(path, children):
    write_json(path, [c.record() for c in children if c.popen is not None])


def fleet_children(args, info, overrides, out_dir, timing_dir=None):
    """The fleet's processes, the gateway last; with timing_dir, the plant and every vessel write
    their timing report there (plant.json, vessel-<id>.json) when they stop. The gateway writes its
    status records (the launcher's mission clock) to DIR/gateway_status.jsonl."""
    plant, vessel, gateway = (paths.find_binary(b) for b in
                              (paths.PLANT_BINARY, paths.VESSEL_BINARY, paths.GATEWAY_BINARY))

    def timing(name):
        return ["--timing-out", os.path.join(timing_dir, name)] if timing_dir else []

    def checkpoint(name):
        return ["--checkpoint", os.path.join(out_dir, "checkpoints", name)]

    def record(vid):  # the vessel's tick record (firmware.record_ticks), for tools/flotilla replay
        return ["--record", os.path.join(out_dir, "records", f"vessel-{vid}.flrc")]

    def fault_record(name):  # when the faults it makes start and end, at its mission time
        return ["--fault-record", os.path.join(out_dir, FAULT_RECORD_DIR, f"{name}.jsonl")]
    common = ["--clock", args.clock, "--domain", str(args.domain),
              "--transport", args.transport]
    keys = security.fleet_keys(info, out_dir, int(args.domain))
    if keys:
        common += ["--security-dir", keys]
    sets = [x for kv in overrides for x in ("--set", kv)]
    logs = os.path.join(out_dir, "logs")
    children = discovery.discovery_children(info, out_dir, lambda role, argv, log: FleetChild(role, None, argv, log))
    children += [FleetChild("plant", None,
                           [plant, "--scenario", args.scenario] + common + sets
                           + timing("plant.json") + checkpoint("plant.ckpt") + fault_record("plant"),
                           os.path.join(logs, "plant.log"))]
    for vid in (int(v) for v in info["vessel_ids"]):
        children.append(FleetChild(
            "vessel", vid,
            [vessel, "--scenario", args.scenario, "--vessel-id", str(vid)] + common + sets
            + timing(f"vessel-{vid}.json") + checkpoint(f"vessel-{vid}.ckpt") + record(vid)
            + fault_record(f"vessel-{vid}"),
            os.path.join(logs, f"vessel-{vid}.log")))
    status = [STATUS_OPTION, os.path.join(out_dir, STATUS_FILE)]
    children.append(FleetChild("gateway", None,
                               [gateway, "--scenario", args.scenario, "--out", out_dir]
                               + common + sets
                               + ["--journal", os.path.join(out_dir, "checkpoints", "gateway.journal")]
                               + status
                               + (["--mcap", os.path.join(out_dir, MCAP_FILE)] if getattr(args, "mcap", False) else [])
                               + (["--nmea"] if getattr(args, "nmea", False) else [])
                               + (["--view-port", str(info["view_port"])] if getattr(args, "view", False) else [])
                               + (["--view-case", args.view_case] if getattr(args, "view_case", None) else []),
                               os.path.join(logs, "gateway.log")))
    return children


def stop_fleet(children, state):
    """SIGTERM every live child, wait up to RUN_STOP_GRACE_S (a further signal to the launcher
    cuts the wait short), SIGKILL the stragglers, reap all."""
    live = [c for c in children if c.popen is not None and c.returncode is None]
    for c in live:
        if c.frozen:  # a stopped process cannot act on SIGTERM
            c.signal(signal.SIGCONT)
        c.stopped_by_launcher = signal_name(c.stop_signal)
        c.signal(c.stop_signal)
    signals_at_start = state["count"]
    deadline = time.monotonic() + RUN_STOP_GRACE_S
    while time.monotonic() < deadline and state["count"] == signals_at_start:
        for c in live:
            c.poll()
        live = [c for c in live if c.returncode is None]
        if not live:
            break
        time.sleep(RUN_POLL_S)
    cut_short = state["count"] != signals_at_start
    for c in live:
        if c.returncode is None and not c.poll():
            c.stopped_by_launcher = "SIGKILL"
            c.stop_note = ("still running at a further interrupt after SIGTERM" if cut_short
                           else f"did not stop within {RUN_STOP_GRACE_S:g} s of SIGTERM")
            run_err(f"{c.label} (pid {c.pid}) {c.stop_note}; killing it")
            c.signal(signal.SIGKILL)
    reap(children)


def reap(children):
    """Wait for every started child (SIGKILL always ends one; no zombie) and its tee."""
    for c in children:
        if c.popen is not None and c.returncode is None:
            c.poll(block=True)
    for c in children:
        if c.tee_thread is not None:
            c.tee_thread.join(timeout=2.0)


def judge_after_stop(children, gateway):
    """Verdicts for the fleet processes once all are reaped: a process still running when the
    gateway ended must exit 0 on the launcher's SIGTERM."""
    for c in children:
        if c is gateway or c.popen is None or c.died or c.killed_by_fault:
            continue
        if c.returncode != 0:
            why = None
            if c.stopped_by_launcher == "SIGKILL":
                why = c.stop_note
            elif c.stopped_by_launcher is not None:
                why = f"did not exit cleanly on {c.stopped_by_launcher}"
            c.report_death(why)
