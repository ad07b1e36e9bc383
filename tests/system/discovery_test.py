#!/usr/bin/python3
"""Discovery through the fleet's discovery servers (fleet.discovery: server,
tools/launcher/discovery.py) against simple discovery.

Case 1, on loopback: configs/fleet16.yaml in lockstep for 2 s, security off, discovery server.
The run passes; processes.json lists the two servers (fast-discovery-server), both stopped cleanly
(exit 0 on SIGINT) after the mission; while the fleet runs, every UDP socket of each server is
bound to 127.0.0.1 (ss); each server's log shows it running on its domain port.
Case 2: `flotilla discovery-report --sizes 16 --duration 2` (root: one network namespace per
run): both rows (simple, server) pass and counted discovery packets before the mission and in it;
discovery.csv, discovery.json and discovery.png written; no namespace left. The three runs'
trajectories (case 1's, and the report's two) are equal to the bit: the discovery mode changes
nothing of the mission.
The backup: the paper's fleet with server 0 frozen (SIGSTOP) from its start discovers through
server 1 and starts its mission; with both frozen nothing is discovered (the gateway's start-up
times out naming every vessel), so the fleet discovers through the servers only.
Refusal: fleet.discovery server with security on: exit 2, naming the key; nothing started.
Skipped where network namespaces cannot be made (not root): exit 77; with CI=true, as root with
`ip`, it fails instead.
DDS domains 176, 177.
"""
import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR, describe  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-discovery-test-")
FLEET16 = os.path.join(SOURCE_DIR, "configs", "fleet16.yaml")
SERVER_ROLES = ("discovery-server-0", "discovery-server-1")
DURATION = "2"


CAN_MAKE_NAMESPACES = support.can_make_namespaces("flotilla-discovery-probe")


def read_json(path):
    with open(path) as f:
        return json.load(f)


def read_text(path):
    with open(path, errors="replace") as f:
        return f.read()


def server_sockets(pids):
    """{pid: [local address:port of each UDP socket]} from ss."""
    out = subprocess.run(["ss", "-H", "-u", "-a", "-n", "-p"], capture_output=True, text=True).stdout
    found = {pid: [] for pid in pids}
    for line in out.splitlines():
        for pid in pids:
            if f"pid={pid}," in line:
                found[pid].append(line.split()[3])
    return found


def freeze(pid, signum):
    """SIGSTOP / SIGCONT `pid`; True once done (the process exists)."""
    try:
        os.kill(pid, signum)
        return True
    except ProcessLookupError:
        return False


def run_with_frozen_servers(out, roles, startup_timeout_s=20):
    """The paper's fleet in lockstep for 2 s with discovery server and the servers `roles` frozen
    (SIGSTOP) from their start until the mission runs (or the run ends): (the finished run,
    whether the mission started while they were frozen)."""
    argv = [FLOTILLA, "run", PAPER, "--out", out, "--clock", "lockstep", "--duration", DURATION, "--no-plots",
            "--domain", "176", "--set", "fleet.security=off", "--set", "fleet.discovery=server",
            "--set", f"fleet.startup_timeout_s={startup_timeout_s}"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    frozen, running_while_frozen = [], False
    status = os.path.join(out, "gateway_status.jsonl")
    while proc.poll() is None:
        if not frozen:
            try:
                pids = [p["pid"] for p in read_json(os.path.join(out, "processes.json")) if p["role"] in roles]
            except (OSError, ValueError, KeyError):
                pids = []
            if len(pids) == len(roles) and all(freeze(pid, signal.SIGSTOP) for pid in pids):
                frozen = pids
        elif os.path.exists(status) and any(json.loads(line).get("state") == "running"
                                            for line in read_text(status).splitlines() if line.endswith("}")):
            running_while_frozen = True
            break
        time.sleep(0.02)
    for pid in frozen:
        freeze(pid, signal.SIGCONT)
    out_text, err_text = proc.communicate()
    return subprocess.CompletedProcess(argv, proc.returncode, out_text, err_text), running_while_frozen and bool(frozen)


@support.needs_namespaces(CAN_MAKE_NAMESPACES)
class DiscoveryServerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        support.require_namespaces(CAN_MAKE_NAMESPACES, "the discovery report")
        cls.loopback_run = os.path.join(WORK, "loopback")
        argv = [FLOTILLA, "run", FLEET16, "--out", cls.loopback_run, "--clock", "lockstep", "--duration", DURATION,
                "--no-plots", "--domain", "176", "--set", "fleet.security=off", "--set", "fleet.discovery=server"]
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        cls.sockets = {}
        processes_json = os.path.join(cls.loopback_run, "processes.json")
        while proc.poll() is None:  # the servers' sockets while the fleet runs
            time.sleep(0.3)
            try:
                pids = [p["pid"] for p in read_json(processes_json) if p["role"] in SERVER_ROLES]
            except (OSError, ValueError, KeyError):
                continue
            for pid, addresses in server_sockets(pids).items():
                if addresses:
                    cls.sockets[pid] = addresses
        out, err = proc.communicate()
        cls.loopback_result = subprocess.CompletedProcess(argv, proc.returncode, out, err)

    def test_the_fleet_runs_through_two_servers_on_loopback(self):
        self.assertEqual(self.loopback_result.returncode, 0, describe(self.loopback_result))
        self.assertIn("2 discovery servers", self.loopback_result.stderr)
        servers = [p for p in read_json(os.path.join(self.loopback_run, "processes.json")) if p["role"] in SERVER_ROLES]
        self.assertEqual(sorted(p["role"] for p in servers), list(SERVER_ROLES))
        for p in servers:
            self.assertEqual((p["status"], p["exit_code"]), ("exited", 0), p)
            log = read_text(p["log"])
            self.assertIn("### Server is running ###", log)
            self.assertIn("### Server shut down ###", log)  # SIGINT: its clean stop
            self.assertIn("UDPv4:[127.0.0.1]:", log)
        self.assertEqual(len(self.sockets), 2, f"sockets seen while the fleet ran: {self.sockets}")
        for pid, addresses in self.sockets.items():
            self.assertTrue(all(a.startswith("127.0.0.1:") for a in addresses), f"server {pid}: {addresses}")

    def test_the_report_counts_both_modes_and_the_mission_is_the_same(self):
        report = os.path.join(WORK, "report")
        r = subprocess.run([FLOTILLA, "discovery-report", "--out", report, "--sizes", "16", "--duration", DURATION,
                            "--domain", "177"], capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 0, describe(r))
        with open(os.path.join(report, "discovery.csv")) as f:
            rows = {row["discovery"]: row for row in csv.DictReader(f)}
        self.assertEqual(sorted(rows), ["server", "simple"])
        for mode, row in rows.items():
            self.assertEqual(row["exit_code"], "0", row)
            self.assertGreater(int(row["packets_to_start"]), 0, row)
            self.assertGreater(float(row["packets_per_s_in_mission"]), 0.0, row)
            self.assertGreater(float(row["launch_to_mission_s"]), 0.0, row)
        self.assertTrue(os.path.getsize(os.path.join(report, "discovery.png")) > 0)
        self.assertEqual(len(read_json(os.path.join(report, "discovery.json"))["rows"]), 2)
        left = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        self.assertNotIn("fltdisc", left)
        trajectories = [read_text(os.path.join(d, "trajectory.csv")) for d in
                        (self.loopback_run, os.path.join(report, "N16-simple"), os.path.join(report, "N16-server"))]
        self.assertGreater(len(trajectories[0].splitlines()), 2)
        self.assertEqual(trajectories[1], trajectories[0], "simple discovery's mission differs from the server's")
        self.assertEqual(trajectories[2], trajectories[0], "the report's server run differs from the loopback one")

    def test_the_backup_server_alone_discovers_the_fleet(self):
        result, frozen_at_start = run_with_frozen_servers(os.path.join(WORK, "backup"), [SERVER_ROLES[0]])
        self.assertEqual(result.returncode, 0, describe(result))
        self.assertTrue(frozen_at_start, "the mission started only after server 0 was thawed")

    def test_without_a_server_nothing_is_discovered(self):
        out = os.path.join(WORK, "no-server")
        result, _ = run_with_frozen_servers(out, list(SERVER_ROLES), startup_timeout_s=8)
        self.assertNotEqual(result.returncode, 0, describe(result))
        gateway = read_text(os.path.join(out, "logs", "gateway.log"))
        self.assertIn("fleet not up within fleet.startup_timeout_s = 8 s", gateway)
        for vessel in range(1, 5):
            self.assertIn(f"vessel {vessel}: no telemetry", gateway)

    def test_servers_with_security_on_are_refused_before_anything_starts(self):
        out = os.path.join(WORK, "refused")
        r = subprocess.run([FLOTILLA, "run", FLEET16, "--out", out, "--set", "fleet.discovery=server"],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 2, describe(r))
        self.assertIn("fleet.discovery", r.stderr)
        self.assertIn("no DDS Security", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "logs")))


if __name__ == "__main__":
    support.main(WORK)
