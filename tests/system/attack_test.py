#!/usr/bin/python3
"""Attacks as tests (issue 12 item 3), on real fleets started by `tools/flotilla run` on loopback.

flotilla-attacker (Fast DDS, tests/system/attacker_*.cpp) and flotilla-cyclone-attacker (Cyclone
DDS 0.10 with types from idl/flotilla.idl by idlc, tests/system/cyclone_attacker.c; Debian's
cyclonedds-dev and cyclonedds-tools are installed here if missing, for the test only, and the
program is built here) join the fleet's DDS domain. Cases (DDS domains 180..187):
  open fleet (fleet.security off, real time, UDP): a forged FormationCommand of a higher epoch
    stops the mission (every vessel to waiting, the run fails its checks), by either vendor; a
    forged NavState of vessel 2 placed 1 m from vessel 1 pushes vessel 1 off its unattacked path;
  secured fleet (fleet.security on): the attackers without credentials discover none of the
    fleet's endpoints, read none of its samples, and their writes change nothing (the run passes);
    an authenticated vessel-3 attacker is refused vessel 2's NavState writer, the FormationCommand
    writer and a SensorState writer, and allowed its own NavState writer;
  forgeries (security off, lockstep, every crafted sample sent): huge seq, repeated seq, commands
    for unsent samples, contradicting FormationCommands, each rejected and counted in Telemetry
    and the plant's log, the trajectory equal to the uninjected lockstep run's; over-limit tau
    answering genuine samples cannot leave the trajectory unchanged (it answers the tick in the
    vessel's place), so it is asserted saturated and counted, and no vessel lost.
Exit 0 all passed, 1 a failure, 77 (ctest SKIP_RETURN_CODE) a case skipped and none failed.
"""
import csv
import ctypes
import json
import math
import os
import re
import shutil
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
ATTACKER = os.path.join(BIN_DIR, "flotilla-attacker")
WORK = tempfile.mkdtemp(prefix="flotilla-attack-test-")
CYCLONE_PACKAGES = ("cyclonedds-dev", "cyclonedds-tools")
FLEET_BINARIES = ("flotilla-plant", "flotilla-vessel", "flotilla-gateway", "flotilla-attacker",
                  "flotilla-cyclone-attacker")
REALTIME_S = 25           # every real-time mission
LOCKSTEP_S = 20
OVER_LIMIT_S = 8
ATTACK_DELAY_S = 6        # forgers attack this long after they saw the mission running
PUSH_DELAY_S = 8
PUSH_MIN_M = 1.0          # vessel 1 pushed at least this far off the unattacked run (3.98 m measured)
REALTIME_REPEAT_M = 0.05  # two unattacked real-time runs agree to this (fleet_test's bound)
LOCKSTEP_EQUAL = 1e-9
CHECKS = """checks:
  fleet:
    min_pairwise_distance_m: {min: 3.5}
    final_pos_error_m: {max: 0.05}
"""
TRAJECTORY_COLUMNS = ("x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps", "tau_x_n", "tau_y_n", "tau_n_nm")


def die_with_parent():
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def short_scenario():
    """paper.yaml with checks that hold for a mission shorter than 30 s."""
    kept, skipping = [], False
    with open(PAPER) as f:
        for line in f.read().splitlines():
            if line and not line[0].isspace() and not line.startswith("#"):
                skipping = line.startswith("checks:")
            if not skipping:
                kept.append(line)
    path = os.path.join(WORK, "attack.yaml")
    with open(path, "w") as f:
        f.write("\n".join(kept) + "\n" + CHECKS)
    return path


def build_cyclone_attacker():
    """(path of flotilla-cyclone-attacker, None) or (None, why not)."""
    why = support.install_debian_packages(CYCLONE_PACKAGES, "the attack tests")
    if why:
        return None, why
    out = os.path.join(WORK, "cyclone")
    os.makedirs(out, exist_ok=True)
    steps = (["idlc", "-l", "c", os.path.join(SOURCE_DIR, "idl", "flotilla.idl")],
             ["cc", "-O1", "-I.", "-o", "flotilla-cyclone-attacker",
              os.path.join(SOURCE_DIR, "tests", "system", "cyclone_attacker.c"), "flotilla.c", "-lddsc"])
    for argv in steps:
        r = subprocess.run(argv, cwd=out, capture_output=True, text=True)
        if r.returncode != 0:
            return None, f"{' '.join(argv)}: {support.describe(r)}"
    return os.path.join(out, "flotilla-cyclone-attacker"), None


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def trajectory(run_dir):
    return {(r["t_s"], r["vessel"]): r for r in read_csv(os.path.join(run_dir, "trajectory.csv"))}


def last_telemetry(run_dir):
    last = {}
    for row in read_csv(os.path.join(run_dir, "telemetry.csv")):
        last[int(row["vessel"])] = row
    return last


def metrics(run_dir):
    with open(os.path.join(run_dir, "metrics.json")) as f:
        return json.load(f)


def plant_log(run_dir):
    with open(os.path.join(run_dir, "logs", "plant.log"), errors="replace") as f:
        return f.read()


class Run:
    """`tools/flotilla run` in the background, and attackers beside it; all ended by stop()."""

    def __init__(self, name, domain, clock="realtime", duration_s=REALTIME_S, security=False, transport="udp"):
        self.out, self.domain, self.clock = os.path.join(WORK, name), domain, clock
        self.attackers = []
        busy = support.processes_on_domain(domain, FLEET_BINARIES)
        assert not busy, f"domain {domain} in use by {busy}"
        argv = [FLOTILLA, "run", SCENARIO, "--out", self.out, "--duration", str(duration_s), "--clock", clock,
                "--domain", str(domain), "--no-plots", "--set", f"fleet.security={'on' if security else 'off'}"]
        if clock == "realtime":
            argv += ["--transport", transport]
        self.transport = transport if clock == "realtime" else "both"
        self.log = open(os.path.join(WORK, f"{name}.log"), "w")
        self.proc = subprocess.Popen(argv, stdout=self.log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                     preexec_fn=die_with_parent)

    def attacker(self, mode, *args, binary=ATTACKER, tool_index=0):
        """Starts an attacker; its JSON summary comes from result()."""
        argv = [binary, mode, "--domain", str(self.domain), "--tool-index", str(tool_index), *args]
        if binary == ATTACKER:
            argv += ["--transport", self.transport]
        p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                             preexec_fn=die_with_parent)
        self.attackers.append(p)
        return p

    @staticmethod
    def result(p, timeout=120, stop=False):
        if stop:
            p.send_signal(signal.SIGTERM)
        stdout, stderr = p.communicate(timeout=timeout)
        assert p.returncode == 0, f"attacker exit {p.returncode}: {stdout}\n{stderr[-2000:]}"
        return json.loads(stdout.strip().splitlines()[-1])

    def wait(self, timeout=240):
        rc = self.proc.wait(timeout=timeout)
        self.log.close()
        return rc

    def stop(self):
        for p in [self.proc, *self.attackers]:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in [self.proc, *self.attackers]:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


class Attacks(unittest.TestCase):
    cyclone = cyclone_why = None

    @classmethod
    def setUpClass(cls):
        for b in ("flotilla-plant", "flotilla-vessel", "flotilla-gateway", "flotilla-attacker"):
            assert os.access(os.path.join(BIN_DIR, b), os.X_OK), f"{b} not built in {BIN_DIR}"
        cls.cyclone, cls.cyclone_why = build_cyclone_attacker()
        if cls.cyclone_why:
            print(f"  Cyclone DDS attacker unavailable: {cls.cyclone_why}", file=sys.stderr)

    def setUp(self):
        self.runs = []

    def tearDown(self):
        for run in self.runs:
            run.stop()
            self.assertEqual(support.processes_on_domain(run.domain, FLEET_BINARIES), [], "processes left")

    def start(self, *args, **kwargs):
        run = Run(*args, **kwargs)
        self.runs.append(run)
        return run

    def assert_mission_stopped_by(self, run, forged, rc):
        self.assertTrue(forged["running_command_read"], forged)
        self.assertEqual(forged["forged"]["mission_state"], 2, forged)  # kMissionStopped
        self.assertGreater(forged["writes"], 0, forged)
        waiting = {}
        for row in read_csv(os.path.join(run.out, "modes.csv")):
            if row["to_mode"] == "waiting" and row["vessel"] not in waiting:
                waiting[row["vessel"]] = float(row["t_s"])
        print(f"  forged epoch {forged['forged']['epoch']}: vessels to waiting at {waiting}; run exit {rc}, "
              f"final_pos_error_m {metrics(run.out)['final_pos_error_m']}", file=sys.stderr)
        self.assertEqual(sorted(waiting), ["1", "2", "3", "4"])
        self.assertTrue(all(t < REALTIME_S - 5 for t in waiting.values()), f"waiting only at the end: {waiting}")
        self.assertNotEqual(rc, 0, "the stopped run passed its checks")
        self.assertFalse(metrics(run.out)["pass"])

    def test_1_open_fleet_forged_formation_command_stops_the_mission(self):
        run = self.start("open_formation", 180)
        attacker = run.attacker("forge-formation", "--delay-s", str(ATTACK_DELAY_S), "--seconds", "10")
        rc = run.wait()
        self.assert_mission_stopped_by(run, Run.result(attacker), rc)

    def test_2_open_fleet_cyclone_forged_formation_command_stops_the_mission(self):
        if not self.cyclone:
            self.skipTest(f"Cyclone DDS attacker unavailable: {self.cyclone_why}")
        run = self.start("open_formation_cyclone", 181)
        attacker = run.attacker("forge-formation", "--delay-s", str(ATTACK_DELAY_S), "--seconds", "10",
                                binary=self.cyclone, tool_index=1)
        rc = run.wait()
        self.assert_mission_stopped_by(run, Run.result(attacker), rc)

    def test_3_open_fleet_forged_nav_state_pushes_vessel_1(self):
        clean = self.start("open_clean", 182)
        listener = clean.attacker("listen", "--seconds", "5")
        heard = Run.result(listener)
        self.assertEqual(clean.wait(), 0, "the unattacked run failed its checks")
        # An open fleet is readable by anyone: the control of case 4's "reads nothing".
        print(f"  open fleet, listener: {heard['samples_total']} samples, {heard['discovered']}", file=sys.stderr)
        self.assertGreater(heard["samples"]["flotilla/nav"], 0, heard)
        self.assertGreater(heard["samples"]["flotilla/formation"], 0, heard)
        self.assertGreater(heard["discovered"]["fleet_publications"], 0, heard)
        run = self.start("open_nav", 183)
        attacker = run.attacker("forge-nav", "--as", "2", "--push", "1", "--delay-s", str(PUSH_DELAY_S),
                                "--seconds", "12", "--distance-m", "1")
        run.wait()
        forged = Run.result(attacker)
        self.assertGreater(forged["writes"], 500, forged)
        start = forged["first_stamp_s"]
        a, b = trajectory(run.out), trajectory(clean.out)
        before = after = 0.0
        for (t, vessel), row in a.items():
            if vessel != "1" or (t, vessel) not in b:
                continue
            d = math.hypot(float(row["x_m"]) - float(b[(t, vessel)]["x_m"]), float(row["y_m"]) - float(b[(t, vessel)]["y_m"]))
            if float(t) < start:
                before = max(before, d)
            else:
                after = max(after, d)
        print(f"  forged NavState of vessel 2 from t {start:.2f} s ({forged['writes']} samples, last seq "
              f"{forged['last_seq']}): vessel 1 off the unattacked run by {before:.4f} m before, {after:.3f} m after",
              file=sys.stderr)
        self.assertLess(before, REALTIME_REPEAT_M)
        self.assertGreater(after, PUSH_MIN_M)

    def test_4_secured_fleet_attackers_see_nothing_change_nothing_and_are_refused(self):
        if not os.path.exists(os.path.join(SOURCE_DIR, "tools", "security", "make_fleet_pki.py")):
            self.skipTest("DDS Security (tools/security) not in this tree")
        run = self.start("secured", 184, security=True)
        keys = os.path.join(run.out, "keys")
        deadline = time.monotonic() + 60
        while not os.path.exists(os.path.join(keys, "vessel_3", "permissions.p7s")) and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(2.0)  # the fleet up and its mission running
        listeners = [run.attacker("listen", "--seconds", "6")]
        if self.cyclone:
            listeners.append(run.attacker("listen", "--seconds", "6", binary=self.cyclone, tool_index=1))
        heard = [Run.result(p) for p in listeners]  # before the forgers, whose own samples they would read
        forgers = [run.attacker("forge-formation", "--wait-s", "3", "--seconds", "8", tool_index=2)]
        if self.cyclone:
            forgers.append(run.attacker("forge-formation", "--wait-s", "3", "--seconds", "8", binary=self.cyclone,
                                        tool_index=3))
        refused = Run.result(run.attacker("unauthorised", "--as", "3", "--security-dir", keys, "--identity", "vessel_3",
                                          tool_index=4))
        forged = [Run.result(p) for p in forgers]
        rc = run.wait()
        for h in heard:
            print(f"  secured fleet, {h.get('vendor', 'fastdds')} listener: {h['samples_total']} samples, "
                  f"{h['discovered']}", file=sys.stderr)
            self.assertEqual(h["samples_total"], 0, h)
            self.assertEqual((h["discovered"]["fleet_publications"], h["discovered"]["fleet_subscriptions"]), (0, 0), h)
        for f in forged:
            print(f"  secured fleet, {f.get('vendor', 'fastdds')} forger: read {f['formation_samples_read']}, "
                  f"wrote {f['writes']} of epoch {f['forged']['epoch']}", file=sys.stderr)
            self.assertFalse(f["running_command_read"], f)
            self.assertGreater(f["writes"], 0, f)
        print(f"  vessel_3 credentials: {refused}", file=sys.stderr)
        for attempt in ("nav_other_vessel", "formation", "sensor_as_plant"):
            self.assertTrue(refused[attempt]["refused"], f"{attempt}: {refused}")
        self.assertFalse(refused["nav_own_control"]["refused"], refused)
        self.assertEqual(rc, 0, "the secured run under attack failed its checks")
        waiting = [r for r in read_csv(os.path.join(run.out, "modes.csv"))
                   if r["to_mode"] == "waiting" and float(r["t_s"]) < REALTIME_S - 1]
        self.assertEqual(waiting, [], "a vessel left the mission")

    def test_5_lockstep_forgeries_rejected_counted_and_trajectory_unchanged(self):
        clean = self.start("lockstep_clean", 185, clock="lockstep", duration_s=LOCKSTEP_S)
        self.assertEqual(clean.wait(), 0)
        run = self.start("lockstep_forged", 186, clock="lockstep", duration_s=LOCKSTEP_S)
        attacker = run.attacker("forgeries", "--reliable", "--seconds", "600",
                                "--kinds", "sensor,nav,actuator.unsent_seq,formation")
        self.assertEqual(run.wait(), 0, "the forged lockstep run failed its checks")
        sent = Run.result(attacker, stop=True)["forgeries"]
        print(f"  forgeries sent: {sent['sent']}", file=sys.stderr)
        for kind in ("sensor.huge_seq", "nav.huge_seq", "nav.repeated_seq", "actuator.unsent_seq", "formation.contradict"):
            self.assertGreater(sent["sent"][kind], 0, kind)
        forged, base = last_telemetry(run.out), last_telemetry(clean.out)
        self.assertEqual(sorted(forged), [1, 2, 3, 4])
        for v, row in sorted(forged.items()):
            counts = {c: int(row[c]) for c in ("rejected_outside_window", "rejected_repeated", "rejected_mission_refused",
                                               "rejected_impossible", "rejected_bad_id")}
            print(f"  vessel {v}: {counts}", file=sys.stderr)
            for column in ("rejected_outside_window", "rejected_repeated", "rejected_mission_refused"):
                self.assertEqual(int(base[v][column]), 0, f"clean run, vessel {v} {column}")
                self.assertGreater(int(row[column]), 0, f"vessel {v} {column}")
        refusals = {int(v): int(n) for v, n in re.findall(r"vessel (\d+): commands refused \d+ \(.*?outside_window (\d+)",
                                                            plant_log(run.out))}
        print(f"  plant: commands refused as unsent (outside_window) {refusals}", file=sys.stderr)
        self.assertEqual(sorted(refusals), [1, 2, 3, 4])
        self.assertTrue(all(n > 0 for n in refusals.values()), refusals)
        a, b = trajectory(run.out), trajectory(clean.out)
        self.assertEqual(sorted(a), sorted(b))
        worst = max(abs(float(a[k][c]) - float(b[k][c])) for k in a for c in TRAJECTORY_COLUMNS)
        print(f"  trajectory: max |forged - clean| {worst:.3g} over {len(a)} rows", file=sys.stderr)
        self.assertLessEqual(worst, LOCKSTEP_EQUAL)

    def test_6_lockstep_over_limit_tau_saturated_and_counted(self):
        # An over-limit tau answering a genuine sample is applied in the vessel's place (without
        # security nothing tells it from the vessel's own): the trajectory cannot stay unchanged.
        run = self.start("lockstep_over_limit", 187, clock="lockstep", duration_s=OVER_LIMIT_S)
        attacker = run.attacker("forgeries", "--reliable", "--seconds", "600", "--kinds", "actuator.over_limit")
        run.wait()
        sent = Run.result(attacker, stop=True)["forgeries"]["sent"]["actuator.over_limit"]
        m = metrics(run.out)
        print(f"  over-limit tau: {sent} sent, commands_saturated {m['commands_saturated']}, vessels_lost "
              f"{m['vessels_lost']}, final_pos_error_m {m['final_pos_error_m']}", file=sys.stderr)
        self.assertGreater(sent, 0)
        self.assertTrue(all(n > 0 for n in m["commands_saturated"]), m["commands_saturated"])
        self.assertEqual(m["vessels_lost"], 0)
        self.assertIn("more than plant.actuators: saturated", plant_log(run.out))


if __name__ == "__main__":
    SCENARIO = short_scenario()
    result = unittest.main(exit=False, verbosity=2).result
    failed = len(result.failures) + len(result.errors)
    print(f"{result.testsRun - failed - len(result.skipped)} passed, {failed} failed, {len(result.skipped)} skipped")
    if failed:
        print(f"run outputs kept in {WORK}")
    else:
        shutil.rmtree(WORK, ignore_errors=True)
    sys.exit(1 if failed else 77 if result.skipped else 0)
