#!/usr/bin/python3
"""Tests of `tools/flotilla run`: the fleet of real processes (plant, vessels, gateway) on loopback.

Each test case uses its own DDS domain id (101, 102, ...). They assert outcomes: exit codes, the
processes of processes.json, trajectory.csv against the offline reproduction, no process left
alive, no Fast DDS shared-memory segment left behind. Run outputs go under one temporary folder,
removed when every test passed and kept (its path printed) otherwise.
"""
import csv
import glob
import json
import math
import re
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER  # noqa: E402

HEADER = "t_s,vessel,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,x_d_m,y_d_m,psi_d_rad,tau_x_n,tau_y_n,tau_n_nm"
FLEET_BINARIES = ("flotilla-plant", "flotilla-vessel", "flotilla-gateway")
SAMPLE_PERIOD_S = 0.5           # paper.yaml output.sample_period_s
REALTIME_NEAR_OFFLINE_M = 0.05    # real-time fleet vs offline sampled reproduction, position
RUN_TIMEOUT_S = 600

WORK = tempfile.mkdtemp(prefix="flotilla-fleet-test-")


# ------------------------------------------------------------------------------ helpers

def flotilla(*args, timeout=RUN_TIMEOUT_S):
    return subprocess.run([FLOTILLA, *args], capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


def out_dir(name):
    path = os.path.join(WORK, name)
    shutil.rmtree(path, ignore_errors=True)
    return path


def shm_files():
    return set(glob.glob("/dev/shm/fastrtps_*"))


def shm_files_held_by_live_processes():
    held = set()
    for proc in glob.glob("/proc/[0-9]*"):
        try:
            with open(os.path.join(proc, "maps")) as f:
                for line in f:
                    i = line.find("/dev/shm/fastrtps_")
                    if i >= 0:
                        held.add(line[i:].split()[0])
        except OSError:
            pass
        for fd in glob.glob(os.path.join(proc, "fd", "*")):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("/dev/shm/fastrtps_"):
                held.add(target.split()[0])
    return held


def leaked_shm(before):
    """New /dev/shm/fastrtps_* files that no live process holds: left behind by the run (the
    run's processes are all gone, so a held file belongs to someone else on this machine)."""
    new = shm_files() - before
    return sorted(new - shm_files_held_by_live_processes()) if new else []


def pid_alive(pid):
    """True if pid is still a process of the fleet (running or an unreaped zombie)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            state = f.read().rsplit(")", 1)[1].split()[0]
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            cmdline = f.read()
    except OSError:
        return False
    return state == "Z" or b"flotilla-" in cmdline


def fleet_processes_on_domain(domain):
    """Pids of live flotilla-plant/vessel/gateway processes started with --domain <domain>."""
    return support.processes_on_domain(domain, FLEET_BINARIES)


def kill_leftovers(domain):
    for pid in fleet_processes_on_domain(domain):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def read_processes(directory):
    with open(os.path.join(directory, "processes.json")) as f:
        return json.load(f)


def read_trajectory(path):
    """(header line, {(sample index, vessel id): (x_m, y_m)}, row count)."""
    with open(path, newline="") as f:
        header = f.readline().rstrip("\r\n")
        rows = list(csv.DictReader(f, fieldnames=header.split(",")))
    table = {}
    for row in rows:
        key = (round(float(row["t_s"]) / SAMPLE_PERIOD_S), int(row["vessel"]))
        table[key] = (float(row["x_m"]), float(row["y_m"]))
    return header, table, len(rows)


def trajectory_lines(path):
    """{(sample index, vessel id): the row's text after t_s and vessel}: every column as written
    (%.17g, so that equal text is equal bits)."""
    with open(path, newline="") as f:
        f.readline()
        table = {}
        for line in f:
            t, vessel, rest = line.rstrip("\r\n").split(",", 2)
            table[(round(float(t) / SAMPLE_PERIOD_S), int(vessel))] = rest
    return table


def replay_vessels(test, run_dir, vessels):
    """tools/flotilla replay for each vessel: every recorded tick bit-equal (replay.json)."""
    for v in vessels:
        out = os.path.join(run_dir, f"replay-{v}")
        result = flotilla("replay", run_dir, "--vessel", str(v), "--out", out)
        test.assertEqual(result.returncode, 0, f"replay of vessel {v}: {result.stdout}{result.stderr}")
        with open(os.path.join(out, "replay.json")) as f:
            replay = json.load(f)
        test.assertGreater(replay["ticks"], 0)
        test.assertEqual(replay["ticks_matched"], replay["ticks"])
        test.assertIsNone(replay["first_difference"])
        print(f"  replay vessel {v}: {replay['ticks_matched']} of {replay['ticks']} ticks bit-equal", file=sys.stderr)


def non_finite_rows(table):
    """The (sample index, vessel id) keys whose position is NaN or infinite, in order."""
    return sorted(k for k, (x, y) in table.items() if not (math.isfinite(x) and math.isfinite(y)))


def log_excerpt(directory, lines=15):
    """The last lines of every log of a run, for failure messages."""
    parts = []
    for log in sorted(glob.glob(os.path.join(directory, "logs", "*.log"))):
        try:
            with open(log, errors="replace") as f:
                tail = f.read().splitlines()[-lines:]
        except OSError:
            continue
        parts.append(f"--- {os.path.basename(log)}\n" + "\n".join(tail))
    return "\n".join(parts)


def describe(result, directory=None):
    text = f"exit {result.returncode}\n--- stderr (tail)\n{result.stderr[-3000:]}"
    if directory:
        text += "\n" + log_excerpt(directory)
    return text


_offline = {}


def offline_run(name, scenario=PAPER, *extra):
    """The offline sampled reproduction of `scenario` into out_dir(name), which it returns."""
    d = out_dir(name)
    result = flotilla("reproduce", scenario, "--mode", "sampled", "--out", d, "--no-plots", *extra)
    assert result.returncode == 0, describe(result)
    return d


def offline_trajectory(duration_s):
    """The offline sampled reproduction of paper.yaml over duration_s (run once per duration)."""
    if duration_s not in _offline:
        d = offline_run(f"offline-{duration_s:g}s", PAPER, "--set", f"duration_s={duration_s:g}")
        _offline[duration_s] = read_trajectory(os.path.join(d, "trajectory.csv"))
    return _offline[duration_s]


def sixteen_vessel_scenario(path):
    """paper.yaml with 16 vessels (a 4 x 4 grid of offsets 5 m apart centred on the origin, each
    starting 1 m back in x and y from its offset) and without the checks section."""
    with open(PAPER) as f:
        lines = f.read().splitlines()
    kept, skipping = [], False
    for line in lines:
        top_level = line and not line[0].isspace() and not line.startswith("#")
        if top_level:
            skipping = line.startswith("vessels:") or line.startswith("checks:")
            if line.startswith("vessels:"):
                kept.append("vessels:")
                for y in (7.5, 2.5, -2.5, -7.5):
                    for x in (-7.5, -2.5, 2.5, 7.5):
                        kept.append(f"  - {{offset_m: [{x}, {y}], initial_position_m: "
                                    f"[{x - 1.0}, {y - 1.0}], initial_heading_rad: 0.0}}")
                continue
        if not skipping:
            kept.append(line)
    with open(path, "w") as f:
        f.write("\n".join(kept) + "\n")


# ------------------------------------------------------------------------------ tests

class FleetRun(unittest.TestCase):
    domain = None

    def tearDown(self):
        if self.domain is not None:
            kill_leftovers(self.domain)  # never let one failed case disturb the next

    def assert_nothing_left(self, directory, pids, shm_before=None):
        alive = [p for p in pids if pid_alive(p)]
        self.assertEqual(alive, [], "processes of the run still alive")
        self.assertEqual(fleet_processes_on_domain(self.domain), [],
                         f"fleet processes on domain {self.domain} still alive")
        if shm_before is not None:
            self.assertEqual(leaked_shm(shm_before), [], "Fast DDS shared memory left behind")

    def assert_clean_fleet(self, directory, vessel_ids):
        processes = read_processes(directory)
        roles = [(p["role"], p["vessel_id"]) for p in processes]
        self.assertEqual(roles, [("plant", None)] + [("vessel", i) for i in vessel_ids]
                         + [("gateway", None)])
        self.assertEqual(len({p["pid"] for p in processes}), len(vessel_ids) + 2)
        for p in processes:
            self.assertEqual((p["status"], p["exit_code"], p["signal"]), ("exited", 0, None),
                             f"{p['role']} {p['vessel_id']}\n" + log_excerpt(directory))
            self.assertTrue(os.path.isfile(p["log"]), p["log"])
        return processes

    def assert_every_vessel_starts_with_the_mission(self, directory, vessel_ids):
        """Each vessel's first mode change out of waiting (modes.csv, mission time) within 0.1 s of
        the mission's start: the gateway starts it only when every link it needs carries data. A
        CI run once started a secure mission whose vessel 4 got the running command 2.64 s late
        and stood still while the others went."""
        with open(os.path.join(directory, "modes.csv")) as f:
            rows = list(csv.DictReader(f))
        started = {}
        for r in rows:
            if r["from_mode"] == "waiting" and int(r["vessel"]) not in started:
                started[int(r["vessel"])] = float(r["t_s"])
        self.assertEqual(sorted(started), vessel_ids, rows)
        late = {v: t for v, t in started.items() if not 0.0 <= t < 0.1}
        self.assertEqual(late, {}, "vessels that left waiting late (s of mission time)")

    def assert_threads_listed(self, processes):
        """processes.json lists each process's threads (sampled during the mission): a vessel's
        own four by name, its control thread at the SCHED_FIFO priority its log says was granted
        (else normal scheduling), and no thread but the main one with a stack over the 512 KiB
        every vessel thread gets."""
        for p in processes:
            self.assertTrue(p["threads"], f"{p['role']} {p['vessel_id']}: no threads listed")
        for p in (p for p in processes if p["role"] == "vessel"):
            by_name = {t["name"]: t for t in p["threads"]}
            for name in ("control", "receive", "transmit", "record-writer"):
                self.assertIn(name, by_name, f"vessel {p['vessel_id']}: {sorted(by_name)}")
            with open(p["log"]) as f:
                granted = re.search(r"control thread: .*SCHED_FIFO (\d+)", f.read())
            control = by_name["control"]
            if granted and int(granted.group(1)) > 0:
                self.assertEqual((control["policy"], control["rt_priority"]), ("SCHED_FIFO", int(granted.group(1))))
            else:
                self.assertEqual(control["policy"], "SCHED_OTHER")
            for t in p["threads"]:
                if t["tid"] != p["pid"] and t["stack_kib"] is not None:
                    self.assertLessEqual(t["stack_kib"], 512, f"vessel {p['vessel_id']}: {t}")

    # a. bad command lines and configs: exit 2, a clear message, nothing started
    def test_a_bad_usage_and_config_exit_2_and_start_nothing(self):
        self.domain = 101
        bad_config = os.path.join(WORK, "unknown_key.yaml")
        with open(PAPER) as source, open(bad_config, "w") as target:
            target.write(source.read() + "\nbogus_key_m: 1.0\n")
        d = out_dir("a-bad")
        common = ["--out", d, "--domain", "101"]
        cases = [
            (["run", "/no/such/scenario.yaml"] + common, "/no/such/scenario.yaml"),
            (["run", PAPER, "--clock", "fast"] + common, "--clock"),
            (["run", PAPER, "--duration", "-1"] + common, "--duration"),
            (["run", PAPER, "--duration", "0"] + common, "--duration"),
            (["run", PAPER, "--transport", "tcp"] + common, "--transport"),
            (["run", PAPER, "--out", d, "--domain", "999"], "--domain"),
            (["run", PAPER, "--domain", "101"], "--out"),
            (["run", PAPER, "--set", "no_equals_sign"] + common, "KEY=VALUE"),
            (["run", bad_config] + common, "bogus_key_m"),
            (["run", PAPER, "--set", "firmware.control_rate_hz=0"] + common, "firmware.control_rate_hz"),
            (["run", PAPER, "--duration", "1e6"] + common, "duration_s"),
        ]
        for args, expected in cases:
            with self.subTest(args=args):
                result = flotilla(*args, timeout=60)
                self.assertEqual(result.returncode, 2, describe(result))
                self.assertIn(expected, result.stderr)
                self.assertNotIn("Traceback", result.stderr)
                self.assertFalse(os.path.exists(os.path.join(d, "processes.json")))
                self.assertFalse(os.path.exists(os.path.join(d, "logs")))
                self.assertEqual(fleet_processes_on_domain(101), [])

    # b. a short lockstep run: 6 processes, all exit 0, the whole trajectory, nothing left behind
    def test_b_lockstep_run_is_complete_and_clean(self):
        self.domain = 102
        d = out_dir("b-lockstep")
        shm_before = shm_files()
        result = flotilla("run", PAPER, "--out", d, "--duration", "10", "--clock", "lockstep",
                          "--domain", "102", "--no-plots")
        processes = read_processes(d) if os.path.exists(os.path.join(d, "processes.json")) else []
        try:
            self.assertEqual(result.returncode, 0, describe(result, d))
            self.assert_threads_listed(self.assert_clean_fleet(d, [1, 2, 3, 4]))
            self.assert_every_vessel_starts_with_the_mission(d, [1, 2, 3, 4])
            with open(os.path.join(d, "trajectory.csv")) as f:
                lines = f.read().splitlines()
            self.assertEqual(lines[0], HEADER)
            self.assertEqual(len(lines) - 1, 4 * 21)  # 4 vessels, every 0.5 s over 10 s
            _, table, _ = read_trajectory(os.path.join(d, "trajectory.csv"))
            self.assertEqual(len(table), 4 * 21)
            self.assertEqual(non_finite_rows(table)[:8], [], "rows with NaN positions")
            self.assertIn("Processes:", result.stdout)  # the summary
        finally:
            self.assert_nothing_left(d, [p["pid"] for p in processes], shm_before)

    # c. lockstep: the fleet of processes computes exactly the offline sampled reproduction, over
    # the paper's whole 120 s: every column of trajectory.csv (pose, velocity, reference, tau)
    # equal as text at 17 significant digits, that is equal bits; and each vessel's record replays
    def test_c_lockstep_equals_offline(self):
        self.domain = 103
        offline_dir = offline_run("c-offline-120s")
        d = out_dir("c-lockstep-120s")
        result = flotilla("run", PAPER, "--out", d, "--clock", "lockstep", "--domain", "103", "--no-plots")
        self.assertEqual(result.returncode, 0, describe(result, d))
        header, _, rows = read_trajectory(os.path.join(d, "trajectory.csv"))
        self.assertEqual(header, HEADER)
        fleet, offline = trajectory_lines(os.path.join(d, "trajectory.csv")), trajectory_lines(os.path.join(offline_dir, "trajectory.csv"))
        self.assertEqual(rows, len(fleet), "duplicate (t_s, vessel) rows")
        self.assertEqual(len(offline), 241 * 4)
        missing, extra = sorted(set(offline) - set(fleet)), sorted(set(fleet) - set(offline))
        self.assertEqual((len(missing), len(extra)), (0, 0),
                         f"(sample, vessel) rows missing {missing[:8]}, extra {extra[:8]}")
        differing = [k for k in sorted(offline) if fleet[k] != offline[k]]
        first = f"first {differing[0]}:\n  fleet   {fleet[differing[0]]}\n  offline {offline[differing[0]]}" if differing else ""
        self.assertEqual(len(differing), 0, f"{len(differing)} rows differ; {first}")
        print(f"\n  lockstep vs offline: {len(offline)} rows x 12 columns equal to the last bit", file=sys.stderr)
        replay_vessels(self, d, [1, 2, 3, 4])

    # d. real time: every vessel's rows, within a few cm of the offline reproduction
    def test_d_realtime_run_near_offline(self):
        self.domain = 104
        _, offline, _ = offline_trajectory(10.0)
        d = out_dir("d-realtime")
        result = flotilla("run", PAPER, "--out", d, "--duration", "10", "--domain", "104")
        self.assertEqual(result.returncode, 0, describe(result, d))
        self.assert_clean_fleet(d, [1, 2, 3, 4])
        self.assert_every_vessel_starts_with_the_mission(d, [1, 2, 3, 4])
        # the timing is not repeatable, the replay from the recorded inputs is
        replay_vessels(self, d, [1, 2, 3, 4])
        header, fleet, _ = read_trajectory(os.path.join(d, "trajectory.csv"))
        self.assertEqual(header, HEADER)
        missing = sorted(set(offline) - set(fleet))
        self.assertEqual(len(missing), 0, f"(sample, vessel) rows missing from the real-time run: "
                                          f"{missing[:8]}")
        self.assertEqual(non_finite_rows(fleet)[:8], [], "(sample, vessel) rows with NaN positions\n"
                         + log_excerpt(d))
        worst = max(((fleet[k][0] - offline[k][0]) ** 2 + (fleet[k][1] - offline[k][1]) ** 2) ** 0.5
                    for k in offline)
        print(f"\n  real time vs offline: max |p - p_offline| = {worst:.3g} m", file=sys.stderr)
        self.assertLessEqual(worst, REALTIME_NEAR_OFFLINE_M)
        for figure in ("fig1_paths.png", "fig4_distances_from_vessel1.png"):
            self.assertTrue(os.path.isfile(os.path.join(d, figure)), figure)

    def start_background_run(self, d, domain, duration_s, *extra):
        os.makedirs(WORK, exist_ok=True)
        stdout = open(d + ".stdout", "w")
        stderr = open(d + ".stderr", "w")
        launcher = subprocess.Popen([FLOTILLA, "run", PAPER, "--out", d, "--duration", str(duration_s),
                                     "--domain", str(domain), "--no-plots", *extra],
                                    stdin=subprocess.DEVNULL, stdout=stdout, stderr=stderr)
        stdout.close()
        stderr.close()
        return launcher

    def wait_for_processes(self, d, launcher, n, timeout_s=60):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                processes = read_processes(d)
                if len(processes) >= n:
                    return processes
            except (OSError, ValueError):
                pass
            if launcher.poll() is not None:
                with open(d + ".stderr") as f:
                    self.fail(f"the launcher ended (exit {launcher.returncode}) before starting the "
                              f"fleet:\n{f.read()[-3000:]}")
            time.sleep(0.05)
        self.fail("processes.json never listed the fleet")

    # e. a vessel killed mid-run is reported, the run fails, nothing is left behind
    def test_e_killed_vessel_is_reported(self):
        self.domain = 105
        d = out_dir("e-kill-vessel-2")
        shm_before = shm_files()
        launcher = self.start_background_run(d, 105, 15)
        try:
            processes = self.wait_for_processes(d, launcher, 6)
            pid = next(p["pid"] for p in processes if p["role"] == "vessel" and p["vessel_id"] == 2)
            time.sleep(5.0)
            self.assertIsNone(launcher.poll(), "the run ended before the kill")
            os.kill(pid, signal.SIGKILL)
            rc = launcher.wait(timeout=120)
        finally:
            if launcher.poll() is None:
                launcher.kill()
                launcher.wait()
        with open(d + ".stderr") as f:
            stderr = f.read()
        self.assertIn(f"vessel 2 (pid {pid}) died: killed by SIGKILL", stderr)
        self.assertEqual(rc, 1, stderr[-3000:])
        processes = read_processes(d)
        vessel2 = next(p for p in processes if p["role"] == "vessel" and p["vessel_id"] == 2)
        self.assertEqual((vessel2["status"], vessel2["signal"], vessel2["pid"]), ("died", "SIGKILL", pid))
        self.assertTrue(all(p["status"] != "running" for p in processes))
        self.assert_nothing_left(d, [p["pid"] for p in processes], shm_before)

    # f. Ctrl-C: the fleet is stopped, exit 130, nothing left behind
    def test_f_interrupt_stops_everything(self):
        self.domain = 106
        d = out_dir("f-interrupt")
        shm_before = shm_files()
        launcher = self.start_background_run(d, 106, 60)
        try:
            self.wait_for_processes(d, launcher, 6)
            time.sleep(4.0)
            self.assertIsNone(launcher.poll(), "the run ended before the interrupt")
            started = time.monotonic()
            launcher.send_signal(signal.SIGINT)
            rc = launcher.wait(timeout=60)
            stop_s = time.monotonic() - started
        finally:
            if launcher.poll() is None:
                launcher.kill()
                launcher.wait()
        with open(d + ".stderr") as f:
            stderr = f.read()
        self.assertEqual(rc, 130, stderr[-3000:])
        self.assertLess(stop_s, 15.0)  # SIGTERM, at most 5 s, SIGKILL, clean-up
        processes = read_processes(d)
        self.assertEqual(len(processes), 6)
        self.assertTrue(all(p["status"] != "running" for p in processes))
        self.assert_nothing_left(d, [p["pid"] for p in processes], shm_before)

    # g. 16 vessels in lockstep: 18 processes, exit 0, every tick recorded (on a loaded machine one
    # slow tick once stalled such a fleet for good; lockstep_gate_test has the cases). Security
    # off: with it on, one clean-clone run of two on 2026-12-24 had vessels 12 and 16 never hear
    # each other (14 of 15 neighbours each for 50 s, the fleet never up), an open start-up bug of
    # secure fleets (README.md, "Known problems") that this case is not about.
    def test_g_sixteen_vessels_lockstep(self):
        self.domain = 107
        scenario = os.path.join(WORK, "fleet16.yaml")
        sixteen_vessel_scenario(scenario)
        d = out_dir("g-sixteen")
        result = flotilla("run", scenario, "--out", d, "--duration", "10", "--clock", "lockstep",
                          "--domain", "107", "--set", "fleet.startup_timeout_s=60", "--set", "fleet.security=off",
                          "--no-plots")
        processes = read_processes(d) if os.path.exists(os.path.join(d, "processes.json")) else []
        try:
            self.assertEqual(len(processes), 18, describe(result, d))
            self.assertEqual(result.returncode, 0, describe(result, d))
            self.assert_clean_fleet(d, list(range(1, 17)))
            header, table, rows = read_trajectory(os.path.join(d, "trajectory.csv"))
            self.assertEqual(header, HEADER)
            self.assertEqual((rows, len(table)), (16 * 21, 16 * 21))
            self.assertEqual(non_finite_rows(table)[:8], [], "rows with NaN positions")
        finally:
            self.assert_nothing_left(d, [p["pid"] for p in processes])


    # h. 32 vessels with the local potential: each vessel is delivered only its neighbourhood's
    # NavStates, and the lockstep fleet still computes exactly the offline sampled run.
    def test_h_thirty_two_vessels_hear_only_their_neighbourhood(self):
        self.domain = 108
        fleet32 = os.path.join(support.SOURCE_DIR, "configs", "fleet32.yaml")
        # Equal to the offline run only if no tick times out (the plant then holds a late vessel's
        # last command). On a loaded machine a lost shared-memory sample waits for Fast DDS's
        # reliable repair, seconds after a heartbeat: the clean-clone run once had one command
        # 5 s late at the default timeout. A 30 s timeout waits for the repair instead.
        overrides = ["--set", "fleet.security=off", "--set", "fleet.startup_timeout_s=120",
                     "--set", "fleet.lockstep_timeout_ms=30000"]
        offline_dir = offline_run("h-offline-5s", fleet32, "--set", "duration_s=5", *overrides)
        # No tick may be held: a vessel's transmit thread once lost a step's command for good when
        # its wait timed out between the control thread's write and post (take_step_report), and
        # the plant held the tick after the 30 s timeout. The gateway's truth must be whole (it
        # lost ticks of the first seconds before the lockstep truth kept them: dds::truth_writer_qos).
        d = out_dir("h-thirty-two")
        result = flotilla("run", fleet32, "--out", d, "--duration", "5", "--clock", "lockstep", "--domain", "108",
                          "--no-plots", *overrides)
        processes = read_processes(d) if os.path.exists(os.path.join(d, "processes.json")) else []
        try:
            self.assertEqual(result.returncode, 0, describe(result, d))
            self.assert_clean_fleet(d, list(range(1, 33)))
            self.assertEqual(support.lockstep_ticks_held(d), [], "a lockstep tick held after the timeout")
            with open(os.path.join(d, "metrics.json")) as f:
                self.assertEqual(json.load(f)["truth_samples_missing"], 0)
            fleet = trajectory_lines(os.path.join(d, "trajectory.csv"))
            offline = trajectory_lines(os.path.join(offline_dir, "trajectory.csv"))
            self.assertEqual(len(offline), 11 * 32)
            with open(os.path.join(d, "logs", "gateway.log")) as f:
                written = [line.strip() for line in f if "truth samples missing" in line]
            self.assertEqual(sorted(fleet), sorted(offline), f"rows recorded; gateway: {written}")
            differing = [k for k in sorted(offline) if fleet[k] != offline[k]]
            self.assertEqual(differing, [], f"{len(differing)} rows differ from the offline run; gateway: {written}")
            with open(os.path.join(d, "metrics.json")) as f:
                metrics = json.load(f)
            delivered = metrics["nav_states_delivered_per_vessel_per_s"]
            everyone = 31 * 100.0  # all N - 1 vessels at the 100 Hz control rate
            # A vessel of the 8 x 4 grid has 2 to 4 vessels within the 7 m filter radius.
            self.assertGreater(delivered, 2 * 100.0 * 0.9, "the filter passes too little")
            self.assertLess(metrics["nav_states_delivered_per_vessel_per_s_max"], 6 * 100.0)
            print(f"\n  32 vessels: {delivered:.0f} NavStates delivered per vessel per s (all 31 would be "
                  f"{everyone:.0f}); lockstep equal to the offline run, {len(offline)} rows", file=sys.stderr)
        finally:
            self.assert_nothing_left(d, [p["pid"] for p in processes])

    # i. Lockstep with a vessel stopped (SIGSTOP) for 2.5 s mid-run: the plant sends the tick's
    # SensorState again every second to the vessels that have not answered (the others wait for
    # the stopped one's NavState), it refuses no command (the questions crossed the answers, so each answered once),
    # the next tick needs no question, and the run equals the offline one. The lockstep timeout is
    # 30 s, so that the vessel's wait for its neighbours (half of it) is longer than the stop: with
    # the paper's 5 s, the vessel woke after its 2.5 s wait, gave up on a neighbour state still in
    # its queue and left the offline run (2 of 8 loaded runs).
    def test_i_a_vessel_that_does_not_answer_is_asked_again(self):
        self.domain = 109
        offline_dir = offline_run("i-offline-120s")
        d = out_dir("i-asked-again")
        launcher = self.start_background_run(d, 109, 120, "--clock", "lockstep", "--set",
                                             "fleet.lockstep_timeout_ms=30000")  # about 15-35 s of wall time
        try:
            processes = self.wait_for_processes(d, launcher, 6)
            pid = next(p["pid"] for p in processes if p["role"] == "vessel" and p["vessel_id"] == 2)
            self.wait_for_log_line(os.path.join(d, "logs", "plant.log"), "mission running", launcher)
            time.sleep(1.0)
            os.kill(pid, signal.SIGSTOP)
            time.sleep(2.5)
            os.kill(pid, signal.SIGCONT)
            try:
                rc = launcher.wait(timeout=180)
            except subprocess.TimeoutExpired:
                self.fail("the run did not end within 180 s:\n" + log_excerpt(d))
        finally:
            if launcher.poll() is None:
                launcher.kill()
                launcher.wait()
        with open(d + ".stderr") as f:
            self.assertEqual(rc, 0, f.read()[-3000:])
        with open(os.path.join(d, "logs", "plant.log")) as f:
            plant = f.read()
        # Every vessel waits for the stopped one's NavState, so the questions go to all of them.
        asked = re.findall(r"tick (\d+): no command from vessel\(s\) ([\d, ]+) after ([\d.]+) s; their SensorState sent again",
                           plant)
        self.assertTrue(asked and all("2" in ids.split(", ") for _, ids, _ in asked), plant[-3000:])
        ticks = sorted({int(tick) for tick, _, _ in asked})
        self.assertGreaterEqual(sum(1 for tick, _, _ in asked if int(tick) == ticks[0]), 2, plant[-3000:])  # at 1 s and 2 s
        # The stopped vessel kept its shared-memory port (dds::kShmHealthyCheckTimeoutMs): the next
        # tick needs no question. With Fast DDS's 1 s check the port was declared dead, and the
        # vessel did not hear the next one or two ticks (a CI run that never ended fits a port
        # never made again).
        self.assertEqual(len(ticks), 1, plant[-3000:])
        self.assertIn("; 0 lockstep timeouts, 1 ticks asked again", plant)
        refused = re.findall(r"vessel (\d+): commands refused (\d+) ", plant)
        self.assertEqual(refused, [(str(v), "0") for v in (1, 2, 3, 4)], plant[-3000:])
        fleet = trajectory_lines(os.path.join(d, "trajectory.csv"))
        offline = trajectory_lines(os.path.join(offline_dir, "trajectory.csv"))
        self.assertEqual(len(offline), 241 * 4)
        self.assertEqual(sorted(fleet), sorted(offline))
        self.assertEqual([k for k in sorted(offline) if fleet[k] != offline[k]], [], "rows that differ from the offline run")
        print(f"\n  vessel 2 stopped 2.5 s: ticks {ticks} asked again {len(asked)} times, no command refused, "
              f"lockstep equal to the offline run", file=sys.stderr)

    def wait_for_log_line(self, path, text, launcher, timeout_s=90):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if os.path.exists(path):
                with open(path, encoding="utf-8", errors="replace") as f:
                    if text in f.read():
                        return
            self.assertIsNone(launcher.poll(), f"the run ended before {text!r} in {path}")
            time.sleep(0.1)
        self.fail(f"no {text!r} in {path} within {timeout_s} s")


if __name__ == "__main__":
    support.main(WORK)
