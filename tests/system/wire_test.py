#!/usr/bin/python3
"""Bad samples on the wire: a fleet of real processes under flotilla-wire-injector.

The fleet (plant, four vessels, gateway) is started process by process on loopback, each case on
its own DDS domain (140, 141, 142), with flotilla-wire-injector publishing NaN, Inf, wrong and
unknown ids, bad stamps and impossible values at the vessels for the whole run. Asserted:
  - every vessel counts rejections of each cause (telemetry.csv, its last row per vessel);
  - lockstep: nothing gets through, so the trajectory (positions and thrust) equals the offline
    sampled reproduction to LOCKSTEP_EQUALS_OFFLINE (the same holds without the injector: the
    baseline case shows that the comparison is sound);
  - real time: the formation keeps its distances and no vessel ever enters failsafe;
  - no process is left alive afterwards (each is stopped and reaped, on failure too).
Run outputs go under one temporary folder, removed when every case passed and kept otherwise.
"""
import csv
import ctypes
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR  # noqa: E402

BIN_DIR = os.environ.get("FLOTILLA_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
VESSELS = 4                        # paper.yaml's fleet
LOCKSTEP_DURATION_S = 20.0
REALTIME_DURATION_S = 15.0
LOCKSTEP_EQUALS_OFFLINE = 1e-9     # per value of trajectory.csv (as printed), lockstep vs offline
MIN_PAIRWISE_DISTANCE_M = 3.5      # paper.yaml checks.fleet
COMPARED_COLUMNS = ("x_m", "y_m", "tau_x_n", "tau_y_n", "tau_n_nm")
REJECT_COLUMNS = ("rejected_non_finite", "rejected_bad_id", "rejected_bad_stamp", "rejected_impossible")
PROCESS_BINARIES = ("flotilla-plant", "flotilla-vessel", "flotilla-gateway", "flotilla-wire-injector")
INJECTOR_KINDS = (
    "nav.nan", "nav.inf", "nav.unknown_id", "nav.impossible_speed", "nav.impossible_position",
    "nav.stamp_inconsistent", "nav.stamp_future_inconsistent", "nav.stamp_future_consistent",
    "nav.stamp_negative", "nav.stamp_past_consistent", "sensor.wrong_id", "sensor.nan",
    "sensor.impossible_speed", "sensor.stamp_inconsistent",
)
GATEWAY_TIMEOUT_S = {"lockstep": 150, "realtime": 90}
STOP_TIMEOUT_S = 20
INJECTOR_DURATION_S = 600          # longer than any run: it is stopped with the fleet

WORK = tempfile.mkdtemp(prefix="flotilla-wire-test-")


# ------------------------------------------------------------------------------ helpers

def processes_on_domain(domain):
    """Pids of live Flotilla processes (fleet or injector) started with --domain <domain>."""
    return support.processes_on_domain(domain, PROCESS_BINARIES)


def die_with_parent():
    """In the child before exec: SIGTERM when the test process dies (even by SIGKILL, e.g. a
    ctest timeout), so that no fleet process outlives it."""
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def load_average():
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "?"


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def last_row_per_vessel(rows):
    last = {}
    for row in rows:  # in arrival order; the counters only grow
        last[int(row["vessel"])] = row
    return last


def injector_counts(log_text):
    """{kind: samples sent} from the injector's summary table."""
    counts = {}
    for line in log_text.splitlines():
        m = re.match(r"^\s+([a-z_]+\.[a-z_]+)\s+(\d+)\s+(\d+)\s", line)
        if m:
            counts[m.group(1)] = int(m.group(2))
    return counts


def max_trajectory_difference(fleet_rows, offline_rows):
    """(largest |fleet - offline| over COMPARED_COLUMNS, where) on the same (t_s, vessel) keys."""
    fleet = {(r["t_s"], r["vessel"]): r for r in fleet_rows}
    offline = {(r["t_s"], r["vessel"]): r for r in offline_rows}
    if sorted(fleet) != sorted(offline):
        missing = sorted(set(offline) - set(fleet))[:5]
        extra = sorted(set(fleet) - set(offline))[:5]
        raise AssertionError(f"trajectory rows differ: missing {missing}, extra {extra}")
    worst, where = -1.0, None
    for key, expected in offline.items():
        for column in COMPARED_COLUMNS:
            a, b = float(fleet[key][column]), float(expected[column])
            d = abs(a - b) if math.isfinite(a) and math.isfinite(b) else math.inf
            if d > worst:
                worst, where = d, (key, column, a, b)
    return worst, where


class Fleet:
    """A fleet started process by process; stop() ends and reaps every one of them."""

    def __init__(self, domain, clock, duration_s, out, inject):
        self.domain, self.clock, self.out = domain, clock, out
        os.makedirs(out, exist_ok=True)
        # security off: the injector writes on the wire as an outsider would (the attack test shows
        # security keeping it out); the validation must reject every bad sample by itself
        self.common = ["--scenario", PAPER, "--clock", clock, "--domain", str(domain),
                       "--set", f"duration_s={duration_s:g}", "--set", "fleet.security=off"]
        self.inject = inject
        self.procs = {}   # name -> Popen, in start order
        self.logs = {}

    def _start(self, name, argv):
        log = open(os.path.join(self.out, f"{name}.log"), "w")
        self.logs[name] = log
        self.procs[name] = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, cwd=SOURCE_DIR,
                                            preexec_fn=die_with_parent)

    def start(self):
        self._start("plant", [os.path.join(BIN_DIR, "flotilla-plant"), *self.common])
        for i in range(1, VESSELS + 1):
            self._start(f"vessel_{i}", [os.path.join(BIN_DIR, "flotilla-vessel"), *self.common,
                                        "--vessel-id", str(i)])
        if self.inject:
            argv = [os.path.join(BIN_DIR, "flotilla-wire-injector"), "--domain", str(self.domain),
                    "--vessels", str(VESSELS), "--duration-s", str(INJECTOR_DURATION_S), "--seed", "1"]
            if self.clock == "lockstep":
                argv.append("--reliable")  # the vessels' lockstep readers are reliable
            self._start("injector", argv)
        self._start("gateway", [os.path.join(BIN_DIR, "flotilla-gateway"), *self.common,
                                "--out", self.out])

    def wait_for_gateway(self, timeout_s):
        return self.procs["gateway"].wait(timeout=timeout_s)

    def stop(self):
        """SIGTERM to every process still running, then wait; SIGKILL whatever does not end."""
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + STOP_TIMEOUT_S
        for proc in self.procs.values():
            try:
                proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for log in self.logs.values():
            log.close()
        return {name: proc.returncode for name, proc in self.procs.items()}

    def log(self, name):
        with open(os.path.join(self.out, f"{name}.log"), errors="replace") as f:
            return f.read()


# ------------------------------------------------------------------------------ cases

class WireInjection(unittest.TestCase):
    offline_rows = None

    @classmethod
    def setUpClass(cls):
        for binary in PROCESS_BINARIES:
            path = os.path.join(BIN_DIR, binary)
            if not os.access(path, os.X_OK):
                raise AssertionError(f"{path} not built: cmake --build build -j2")
        out = os.path.join(WORK, "offline")
        result = subprocess.run([FLOTILLA, "reproduce", PAPER, "--mode", "sampled", "--out", out,
                                 "--set", f"duration_s={LOCKSTEP_DURATION_S:g}", "--no-plots"],
                                capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
        if result.returncode != 0:
            raise AssertionError(f"offline reproduction failed ({result.returncode}): {result.stderr}")
        cls.offline_rows = read_csv(os.path.join(out, "trajectory.csv"))

    def setUp(self):
        self.fleet = None

    def tearDown(self):
        if self.fleet is not None:
            self.fleet.stop()  # idempotent: the processes of a failed case are ended here
            self.assertEqual(processes_on_domain(self.fleet.domain), [],
                             f"processes on domain {self.fleet.domain} still alive")

    def run_fleet(self, name, domain, clock, duration_s, inject):
        """Runs the fleet to the gateway's exit; returns (gateway exit code, other exit codes)."""
        busy = processes_on_domain(domain)
        self.assertEqual(busy, [], f"domain {domain} is in use by other Flotilla processes {busy}; "
                                   "its traffic would mix with this case's")
        self.fleet = Fleet(domain, clock, duration_s, os.path.join(WORK, name), inject)
        self.fleet.start()
        try:
            gateway = self.fleet.wait_for_gateway(GATEWAY_TIMEOUT_S[clock])
        except subprocess.TimeoutExpired:
            self.fail(f"the gateway did not exit within {GATEWAY_TIMEOUT_S[clock]} s")
        codes = self.fleet.stop()
        self.assertEqual(processes_on_domain(domain), [], f"processes on domain {domain} still alive")
        self.assertEqual(gateway, 0, f"gateway exit {gateway} (load average {load_average()}):\n"
                                     f"{self.fleet.log('gateway')[-3000:]}")
        for proc_name, code in codes.items():
            self.assertEqual(code, 0, f"{proc_name} exit {code}:\n{self.fleet.log(proc_name)[-2000:]}")
        return self.fleet.out

    def assert_every_vessel_rejected(self, out):
        last = last_row_per_vessel(read_csv(os.path.join(out, "telemetry.csv")))
        self.assertEqual(sorted(last), list(range(1, VESSELS + 1)), "telemetry of every vessel")
        for vessel, row in sorted(last.items()):
            counts = {c: int(row[c]) for c in REJECT_COLUMNS + ("rejected_out_of_order", "accepted_samples")}
            print(f"  vessel {vessel} at t {row['t_s']} s: {counts}", file=sys.stderr)
            for column in REJECT_COLUMNS:
                self.assertGreater(int(row[column]), 0, f"vessel {vessel} {column}")

    def assert_injector_sent_every_kind(self):
        counts = injector_counts(self.fleet.log("injector"))
        print(f"  injector sent {sum(counts.values())}: {counts}", file=sys.stderr)
        for kind in INJECTOR_KINDS:
            self.assertGreater(counts.get(kind, 0), 0, f"injector kind {kind}")

    def assert_equals_offline(self, out):
        worst, where = max_trajectory_difference(read_csv(os.path.join(out, "trajectory.csv")), self.offline_rows)
        print(f"  max |fleet - offline| over {', '.join(COMPARED_COLUMNS)}: {worst:.3g}"
              + (f" at {where}" if worst > 0 else ""), file=sys.stderr)
        self.assertLessEqual(worst, LOCKSTEP_EQUALS_OFFLINE, f"largest difference at {where}")

    def test_1_lockstep_without_injection_equals_offline(self):
        # GIVEN a clean lockstep fleet  WHEN it flies the paper scenario for 20 s
        out = self.run_fleet("lockstep_clean", 142, "lockstep", LOCKSTEP_DURATION_S, inject=False)
        # THEN its trajectory is the offline sampled reproduction's (the baseline of case 2)
        self.assert_equals_offline(out)

    def test_2_lockstep_rejects_every_bad_sample_and_flies_as_offline(self):
        # GIVEN a lockstep fleet and the injector (reliable) for the whole run
        out = self.run_fleet("lockstep_injected", 140, "lockstep", LOCKSTEP_DURATION_S, inject=True)
        # THEN every kind was sent, every vessel rejected samples of every cause
        self.assert_injector_sent_every_kind()
        self.assert_every_vessel_rejected(out)
        # AND nothing got through: the control outputs and the paths are the offline ones
        self.assert_equals_offline(out)

    def test_3_realtime_rejects_every_bad_sample_and_keeps_formation(self):
        # GIVEN a real-time fleet and the injector (best effort) for the whole run
        out = self.run_fleet("realtime_injected", 141, "realtime", REALTIME_DURATION_S, inject=True)
        self.assert_injector_sent_every_kind()
        self.assert_every_vessel_rejected(out)
        # THEN the vessels keep their distance and none ever fails safe
        with open(os.path.join(out, "metrics.json")) as f:
            metrics = json.load(f)
        print(f"  min_pairwise_distance_m {metrics['min_pairwise_distance_m']}", file=sys.stderr)
        self.assertIsNotNone(metrics["min_pairwise_distance_m"], "min_pairwise_distance_m is not a number")
        self.assertGreaterEqual(metrics["min_pairwise_distance_m"], MIN_PAIRWISE_DISTANCE_M,
                                f"load average {load_average()}")
        failsafe = [r for r in read_csv(os.path.join(out, "modes.csv"))
                    if "failsafe" in (r["from_mode"], r["to_mode"])]
        self.assertEqual(failsafe, [], f"mode transitions into or out of failsafe (load average {load_average()})")
        failsafe_telemetry = [r for r in read_csv(os.path.join(out, "telemetry.csv")) if r["mode"] == "failsafe"]
        self.assertEqual(failsafe_telemetry[:3], [], "telemetry in failsafe")


if __name__ == "__main__":
    support.main(WORK)
