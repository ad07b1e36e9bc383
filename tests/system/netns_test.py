#!/usr/bin/python3
"""The fleet on separate network hosts (fleet.network: namespaces, tools/netns/): one network
namespace per process with its own address on a veth pair to a bridge, UDP only, and the network
faults applied by nftables to the real packets.

Case: 20% loss on every inter-vessel link for the whole run, and vessel 2 partitioned from the
other vessels from 8 s to 11 s, and a delay on one link (tc netem where the kernel has it, else
skipped with the reason), on a 15 s real-time run; a namespace left by an earlier
(crashed) run exists before it starts. Asserted: the stale namespace is removed and the run
completes with every process exiting 0; nftables dropped 15-25 % of the packets on every
inter-vessel link (at least 500 each) and none on any other link; the formation holds (no pair
closer than 3.0 m, error <= 0.1 m); the other vessels detect the partition within 0.5 s and come
back within 1 s of its end; no namespace of the run is left. Then a run interrupted by SIGINT
while it runs: exit 130 and no namespace left; and a scenario with a kind nftables cannot apply
(bursty_loss) is refused with exit 2. Skipped where network namespaces cannot be made (not root):
exit 77, which ctest shows as skipped; but with CI=true, as root with `ip` installed, a failure
to make them fails the test instead of skipping it.
The same faulted run again with two vessels a host (--vessels-per-host 2: vessels 1, 2 on one
namespace and address, 3, 4 on another): the same assertions, and the links inside a host, which
go over its lo, dropped like the others (vessel 2's partition includes vessel 1 on its own host),
told apart by each process's ports. And
--vessels-per-host on loopback is refused. Last, configs/fleet32.yaml in lockstep on four hosts of
eight vessels: its trajectory equals the offline sampled run's byte for byte.
DDS domains 160..164.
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
from system_test_support import FLOTILLA, PAPER, describe  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-netns-test-")
PARTITION = (8.0, 11.0)
NEIGHBOUR_LOST = 4  # mode reason bit (firmware/README.md)
VESSEL_PIDS = {2, 3, 4, 5}  # participant ids of vessels 1..4
# The 20 % loss is on from before the mission, so the secure discovery runs through it. Fast DDS
# 2.9.1 resends a lost key token of DDS Security on its volatile message writer's heartbeat, every
# 3 s (fixed in its SecurityManager), so start-up takes 3 s steps: 3-13 s in 12 runs here, more
# than the scenario's 30 s in one CI run (two vessels that had not heard each other for 24 s).
STARTUP_TIMEOUT_S = 90.0

FAULTS = f"""
faults:
  - {{kind: loss, start_s: 0, links: [{{from: vessels, to: vessels}}], params: {{probability: 0.2}}}}
  - {{kind: partition, start_s: {PARTITION[0]}, end_s: {PARTITION[1]}, isolate: vessel_2}}
  - {{kind: delay, start_s: 12, end_s: 13, links: [{{from: vessel_1, to: vessel_3}}], params: {{delay_ms: 5, jitter_ms: 1}}}}
"""



def namespaces(domain):
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    return [line.split()[0] for line in listed.splitlines() if line.startswith(f"flt{domain}-")]


CAN_MAKE_NAMESPACES = support.can_make_namespaces("flotilla-netns-probe")


def faulted_scenario():
    scenario = os.path.join(WORK, "netns.yaml")
    with open(PAPER) as src, open(scenario, "w") as dst:
        dst.write(src.read() + FAULTS)
    return scenario


class FaultedFleetChecks:
    """The checks of a 15 s faulted run on DDS domain DOMAIN, started by setUpClass with EXTRA_ARGS."""
    DOMAIN = None
    EXTRA_ARGS = []
    ADDRESS_LAST_OCTETS = (10, 11, 12, 13, 14, 15)  # plant, gateway, vessels 1..4: 10 + participant id

    @classmethod
    def run_fleet(cls):
        cls.scenario = faulted_scenario()
        cls.out = os.path.join(WORK, f"run-{cls.DOMAIN}")
        cls.result = subprocess.run(
            [FLOTILLA, "run", cls.scenario, "--out", cls.out, "--duration", "15", "--domain", str(cls.DOMAIN),
             "--network", "namespaces", "--no-plots", "--set", f"fleet.startup_timeout_s={STARTUP_TIMEOUT_S:g}"]
            + cls.EXTRA_ARGS,
            capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
        cls.left = namespaces(cls.DOMAIN)
        with open(os.path.join(cls.out, "network.json")) as f:
            cls.network = json.load(f)

    def test_1_the_run_completes_on_separate_hosts(self):
        self.assertEqual(self.result.returncode, 0, describe(self.result))
        with open(os.path.join(self.out, "processes.json")) as f:
            processes = json.load(f)
        self.assertEqual([p["exit_code"] for p in processes], [0] * 6, processes)
        for p in processes:
            self.assertEqual(p["argv"][:3], ["ip", "netns", "exec"], p)
        addresses = {h["host"]: h["address"] for h in self.network["hosts"]}
        self.assertEqual([addresses[label] for label in ("plant", "gateway", "vessel 1", "vessel 2", "vessel 3", "vessel 4")],
                         [f"10.231.{self.DOMAIN}.{last}" for last in self.ADDRESS_LAST_OCTETS])

    def test_2_nftables_drops_the_real_packets_of_the_faulted_links_only(self):
        links = self.network["links"]
        self.assertEqual(len(links), 30, links)  # 6 hosts, every directed pair counted
        for link in links:
            if link["from"] in VESSEL_PIDS and link["to"] in VESSEL_PIDS:
                self.assertGreaterEqual(link["packets"], 500, link)
                self.assertGreaterEqual(link["drop_ratio"], 0.15, link)
                if link["from"] != 3 and link["to"] != 3:  # vessel 2's links also carry the partition
                    self.assertLessEqual(link["drop_ratio"], 0.25, link)
            else:
                self.assertGreater(link["packets"], 0, link)
                self.assertEqual(link["dropped"], 0, link)

    def test_3_the_formation_holds_and_the_partition_is_detected_and_recovered(self):
        with open(os.path.join(self.out, "metrics.json")) as f:
            metrics = json.load(f)
        self.assertGreaterEqual(metrics["min_pairwise_distance_m"], 3.0)
        self.assertLessEqual(metrics["max_formation_error_after_10s_m"], 0.1)  # the shape (start-up ramp: 20 s)
        with open(os.path.join(self.out, "modes.csv")) as f:
            rows = list(csv.DictReader(f))
        start, end = PARTITION
        for vessel in ("1", "3", "4"):
            mine = [r for r in rows if r["vessel"] == vessel]
            degraded = [float(r["t_s"]) for r in mine
                        if r["to_mode"] == "degraded" and int(r["reason"]) & NEIGHBOUR_LOST
                        and float(r["t_s"]) >= start - 0.1]
            self.assertTrue(degraded, f"vessel {vessel} never degraded: {mine}")
            self.assertLessEqual(degraded[0] - start, 0.5, f"vessel {vessel}: {mine}")
            nominal = [float(r["t_s"]) for r in mine
                       if r["from_mode"] == "degraded" and r["to_mode"] == "nominal" and float(r["t_s"]) >= end]
            self.assertTrue(nominal, f"vessel {vessel} never came back: {mine}")
            self.assertLessEqual(nominal[0] - end, 1.0, f"vessel {vessel}: {mine}")

    def test_3b_delay_uses_netem_where_the_kernel_has_it_and_is_skipped_with_the_reason_where_not(self):
        netem = self.network["netem"]
        self.assertIsNotNone(netem, self.network)
        delay = [f for f in self.network["faults"] if f["kind"] == "delay"]
        self.assertTrue(delay, self.network["faults"])
        if netem["available"]:
            self.assertIn("applied_at_s", delay[0])
        else:
            self.assertIn("netem", delay[0]["skipped"])
            self.assertIn("skipped", self.result.stderr)

    def test_4_no_namespace_is_left(self):
        self.assertEqual(self.left, [])
        self.assertEqual(self.network["left_behind"], [])



@support.needs_namespaces(CAN_MAKE_NAMESPACES)
class FleetInNamespaces(FaultedFleetChecks, unittest.TestCase):
    DOMAIN = 160

    @classmethod
    def setUpClass(cls):
        support.require_namespaces(CAN_MAKE_NAMESPACES, "the namespace tests")
        # A namespace as a crashed run would leave it (it may be there already, from a run cut short
        # on this machine: then that one is the stale namespace the launcher must remove).
        subprocess.run(["ip", "netns", "add", "flt160-v1"], capture_output=True)
        assert "flt160-v1" in namespaces(160), "the stale namespace flt160-v1 could not be made"
        cls.run_fleet()

    def test_1b_every_process_is_a_host_of_its_own(self):
        self.assertEqual(self.network["namespaces"],
                         ["flt160-plant", "flt160-gw", "flt160-v1", "flt160-v2", "flt160-v3", "flt160-v4"])
        self.assertFalse(any(link["same_host"] for link in self.network["links"]))

    def test_5_an_interrupted_run_leaves_no_namespace(self):
        out = os.path.join(WORK, "interrupted")
        proc = subprocess.Popen([FLOTILLA, "run", self.scenario, "--out", out, "--duration", "30", "--domain", "161",
                                 "--network", "namespaces", "--no-plots"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and "flt161-hub" not in namespaces(161):
            time.sleep(0.2)
        self.assertIn("flt161-hub", namespaces(161))
        time.sleep(3.0)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
        self.assertEqual(proc.returncode, 130, stderr[-3000:])
        self.assertEqual(namespaces(161), [])

    def test_6_kinds_nftables_cannot_apply_are_refused(self):
        bursty = os.path.join(WORK, "bursty.yaml")
        with open(PAPER) as src, open(bursty, "w") as dst:
            dst.write(src.read() + "faults:\n  - {kind: bursty_loss, start_s: 1, links: [{from: vessels, to: vessels}],"
                      " params: {p_good_to_bad: 0.1, p_bad_to_good: 0.1}}\n")
        result = subprocess.run([FLOTILLA, "run", bursty, "--out", os.path.join(WORK, "refused"), "--domain", "162",
                                 "--network", "namespaces"],
                                capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("faults[0].kind: bursty_loss is applied by the DDS transport only", result.stderr)
        self.assertEqual(namespaces(162), [])

    def test_7_vessels_per_host_without_namespaces_is_refused(self):
        result = subprocess.run([FLOTILLA, "run", PAPER, "--out", os.path.join(WORK, "refused-hosts"), "--domain", "162",
                                 "--vessels-per-host", "2"],
                                capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("fleet.vessels_per_host", result.stderr)
        self.assertIn("only with fleet.network namespaces", result.stderr)


@support.needs_namespaces(CAN_MAKE_NAMESPACES)
class TwoVesselsPerHost(FaultedFleetChecks, unittest.TestCase):
    """The same run with vessels 1, 2 on host h1 and 3, 4 on h2: the faults of the links inside a
    host (over its lo) are applied like those between hosts."""
    DOMAIN = 163
    EXTRA_ARGS = ["--vessels-per-host", "2"]
    ADDRESS_LAST_OCTETS = (10, 11, 12, 12, 14, 14)  # a host of vessels: its first vessel's address

    @classmethod
    def setUpClass(cls):
        support.require_namespaces(CAN_MAKE_NAMESPACES, "the namespace tests")
        cls.run_fleet()

    def test_1b_two_vessels_share_each_host(self):
        self.assertEqual(self.network["namespaces"], ["flt163-plant", "flt163-gw", "flt163-h1", "flt163-h2"])
        host_of = {h["host"]: h["namespace"] for h in self.network["hosts"]}
        self.assertEqual([host_of[f"vessel {v}"] for v in (1, 2, 3, 4)], ["flt163-h1"] * 2 + ["flt163-h2"] * 2)
        inside = sorted((link["from"], link["to"]) for link in self.network["links"] if link["same_host"])
        self.assertEqual(inside, [(2, 3), (3, 2), (4, 5), (5, 4)])


@support.needs_namespaces(CAN_MAKE_NAMESPACES)
class ThirtyTwoVesselsOnFourHosts(unittest.TestCase):
    """configs/fleet32.yaml in lockstep for 3 s with 8 vessels a host: the trajectory equals the
    offline sampled run's, byte for byte, and the hosts' links carried the traffic."""

    def test_the_lockstep_fleet_on_four_hosts_equals_the_offline_run(self):
        support.require_namespaces(CAN_MAKE_NAMESPACES, "the namespace tests")
        fleet32 = os.path.join(support.SOURCE_DIR, "configs", "fleet32.yaml")
        overrides = ["--set", "fleet.security=off", "--set", "fleet.lockstep_timeout_ms=30000"]
        offline = os.path.join(WORK, "fleet32-offline")
        result = subprocess.run([FLOTILLA, "reproduce", fleet32, "--mode", "sampled", "--out", offline, "--no-plots",
                                 "--set", "duration_s=3"] + overrides,
                                capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
        self.assertEqual(result.returncode, 0, describe(result))
        # No tick may be held after the timeout (the plant's log says so): one was in 6 of 12 runs
        # on 2026-12-24, and in 0 of 3 since a vessel's transmit thread no longer loses a step's
        # command (take_step_report).
        out = os.path.join(WORK, "fleet32-hosts")
        result = subprocess.run([FLOTILLA, "run", fleet32, "--out", out, "--duration", "3", "--clock", "lockstep",
                                 "--domain", "164", "--network", "namespaces", "--vessels-per-host", "8",
                                 "--no-plots"] + overrides,
                                capture_output=True, text=True, timeout=400, stdin=subprocess.DEVNULL)
        self.assertEqual(result.returncode, 0, describe(result))
        self.assertEqual(support.lockstep_ticks_held(out), [], "a lockstep tick held after the timeout")
        with open(os.path.join(out, "metrics.json")) as f:
            # A waiting repeat of tick 0 stood in for the mission's once, when the gateway lost its
            # first ticks (the rows differed only in the sign of a zero thrust).
            self.assertEqual(json.load(f)["truth_samples_missing"], 0)
        with open(os.path.join(out, "network.json")) as f:
            network = json.load(f)
        self.assertEqual(network["namespaces"], ["flt164-plant", "flt164-gw"] + [f"flt164-h{k}" for k in (1, 2, 3, 4)])
        inside = [link for link in network["links"] if link["same_host"] and link["packets"] > 0]
        across = [link for link in network["links"] if not link["same_host"] and link["packets"] > 0]
        self.assertGreater(len(inside), 0, "no traffic inside a host")
        self.assertGreater(len(across), 0, "no traffic between hosts")
        with open(os.path.join(offline, "trajectory.csv")) as a, open(os.path.join(out, "trajectory.csv")) as b:
            offline_rows, fleet_rows = a.read(), b.read()
        self.assertEqual(fleet_rows.count("\n"), 1 + 7 * 32)  # header + 0, 0.5, ..., 3 s for 32 vessels
        self.assertEqual(fleet_rows, offline_rows)
        self.assertEqual(namespaces(164), [])


if __name__ == "__main__":
    support.main(WORK)
