#!/usr/bin/python3
"""Unit tests of the launcher package (tools/launcher/), no fleet: the reader of the gateway's
status channel (--status-out JSON lines) fed a file written in pieces, the mission clock and the
process-fault timeline it drives, the gateway's --status-out detection, the refusal of timed
faults by a gateway without it, the fleet constants and the subcommand table."""

import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

SOURCE_DIR = os.environ.get("FLOTILLA_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(SOURCE_DIR, "tools"))

from launcher import cli, constants, fleet, fleet_constants, gateway_status, paths, results, shm  # noqa: E402
from launcher.common import UsageError  # noqa: E402
from launcher.process_faults import ProcessFaults  # noqa: E402

FLOTILLA = os.path.join(SOURCE_DIR, "tools", "flotilla")
PAPER = os.path.join(SOURCE_DIR, "configs", "paper.yaml")
WORK = tempfile.mkdtemp(prefix="flotilla-launcher-test-")


def record(t, mission_t, state="running", **extra):
    return {"t_monotonic_s": t, "state": state, "mission_time_s": mission_t, "duration_s": 120.0,
            "vessels_heard": 4, "vessels_lost": 0, **extra}


def line(rec):
    return (json.dumps(rec) + "\n").encode()


class StatusFile:
    """A status file the test appends to as the gateway does (flushed pieces)."""

    def __init__(self, name):
        self.path = os.path.join(WORK, name)

    def append(self, data):
        with open(self.path, "ab") as f:
            f.write(data)
            f.flush()


class TailReader(unittest.TestCase):
    def test_a_missing_file_is_no_record_yet(self):
        tail = gateway_status.StatusTail(os.path.join(WORK, "never-written.jsonl"))
        self.assertEqual(tail.read(), [])
        self.assertEqual(tail.bad_lines, 0)

    def test_a_line_written_in_pieces_is_read_once_whole(self):
        f = StatusFile("pieces.jsonl")
        tail = gateway_status.StatusTail(f.path)
        data = line(record(100.0, 1.5))
        f.append(data[:7])
        self.assertEqual(tail.read(), [])
        f.append(data[7:-1])  # all but its newline: still partial
        self.assertEqual(tail.read(), [])
        f.append(data[-1:] + line(record(101.0, 2.5))[:12])
        self.assertEqual(tail.read(), [record(100.0, 1.5)])
        f.append(line(record(101.0, 2.5))[12:])
        self.assertEqual(tail.read(), [record(101.0, 2.5)])
        self.assertEqual(tail.read(), [])
        self.assertEqual(tail.bad_lines, 0)

    def test_several_lines_at_once_come_in_order_and_a_bad_line_is_counted_and_skipped(self):
        f = StatusFile("many.jsonl")
        tail = gateway_status.StatusTail(f.path)
        f.append(line(record(1.0, None, "waiting")) + b"{not json\n" + b"\n" + b"[1, 2]\n"
                 + line(record(2.0, 0.1)) + line(record(3.0, 1.1)))
        self.assertEqual([r["t_monotonic_s"] for r in tail.read()], [1.0, 2.0, 3.0])
        self.assertEqual(tail.bad_lines, 2)

    def test_a_restarted_gateway_appending_is_read_on(self):
        f = StatusFile("appended.jsonl")
        tail = gateway_status.StatusTail(f.path)
        f.append(line(record(10.0, 5.0)))
        self.assertEqual(len(tail.read()), 1)
        f.append(line(record(20.0, None, "starting")) + line(record(21.0, 16.0)))
        self.assertEqual([r["state"] for r in tail.read()], ["starting", "running"])

    def test_a_truncated_or_replaced_file_is_read_from_its_start(self):
        f = StatusFile("truncated.jsonl")
        tail = gateway_status.StatusTail(f.path)
        f.append(line(record(1.0, 0.5)) + line(record(2.0, 1.5)))
        self.assertEqual(len(tail.read()), 2)
        with open(f.path, "wb") as out:  # truncated: shorter than what was read
            out.write(line(record(3.0, 0.25)))
        self.assertEqual(tail.read(), [record(3.0, 0.25)])
        replacement = f.path + ".new"
        with open(replacement, "wb") as out:
            out.write(line(record(4.0, 0.5)) + line(record(5.0, 1.5)) + line(record(6.0, 2.5)))
        os.replace(replacement, f.path)  # another inode
        self.assertEqual([r["t_monotonic_s"] for r in tail.read()], [4.0, 5.0, 6.0])

    def test_a_concurrent_writer_in_random_pieces_loses_and_doubles_nothing(self):
        f = StatusFile("concurrent.jsonl")
        expected = [record(1000.0 + k, 0.01 * k, extra_text="x" * (k % 37)) for k in range(400)]
        data = b"".join(line(r) for r in expected)
        rng = random.Random(7)

        def writer():
            i = 0
            while i < len(data):
                n = rng.randint(1, 300)
                f.append(data[i:i + n])
                i += n
                time.sleep(0.0005)

        thread = threading.Thread(target=writer)
        tail = gateway_status.StatusTail(f.path)
        got = []
        thread.start()
        while thread.is_alive():
            got += tail.read()
        thread.join()
        got += tail.read()
        self.assertEqual(got, expected)
        self.assertEqual(tail.bad_lines, 0)


class MissionClock(unittest.TestCase):
    def test_the_start_is_t_monotonic_minus_mission_time_and_the_earliest_is_kept(self):
        f = StatusFile("clock.jsonl")
        clock = gateway_status.MissionClock(f.path)
        f.append(line(record(50.0, None, "starting")) + line(record(50.5, None, "waiting")))
        clock.update()
        self.assertIsNone(clock.mission_t0)
        self.assertIsNone(clock.mission_time(60.0))
        self.assertEqual(clock.state, "waiting")
        f.append(line(record(52.0, 1.0)))
        clock.update()
        self.assertEqual(clock.mission_t0, 51.0)
        self.assertAlmostEqual(clock.mission_time(61.25), 10.25)
        f.append(line(record(60.0, 8.0)))  # a mission time that stood still: a later estimate
        clock.update()
        self.assertEqual(clock.mission_t0, 51.0)
        f.append(line(record(62.0, 11.5)) + line(record(180.0, 120.0, "done")))
        clock.update()
        self.assertEqual(clock.mission_t0, 50.5)
        self.assertEqual(clock.state, "done")

    def test_records_without_a_finite_mission_time_give_no_start(self):
        for rec in ({"t_monotonic_s": 1.0}, record(1.0, None), record(None, 1.0), record(True, 0.5),
                    record(1.0, "3"), record(float("nan"), 1.0)):
            self.assertIsNone(gateway_status.mission_start(rec), rec)
        self.assertEqual(gateway_status.mission_start(record(10, 4)), 6.0)

    def test_the_clock_of_this_process_follows_a_record_stamped_with_time_monotonic(self):
        f = StatusFile("now.jsonl")
        clock = gateway_status.MissionClock(f.path)
        f.append(line(record(time.monotonic(), 3.0)))
        clock.update()
        self.assertAlmostEqual(clock.mission_time(), 3.0, delta=0.5)


class ProcessFaultTimeline(unittest.TestCase):
    FAULTS = [{"kind": "kill_vessel", "vessel": 3, "start_s": 40.0, "end_s": 50.0},
              {"kind": "freeze_plant", "start_s": 20.0, "end_s": 21.0},
              {"kind": "stop_gateway", "start_s": 60.0, "end_s": None},
              {"kind": "loss", "start_s": 0.0, "end_s": 5.0}]

    def test_events_are_due_at_the_mission_time_the_status_channel_gives(self):
        f = StatusFile("timeline.jsonl")
        clock = gateway_status.MissionClock(f.path)
        faults = ProcessFaults(self.FAULTS)
        self.assertEqual([(t, a) for t, a, _ in faults.events],
                         [(20.0, "freeze"), (21.0, "thaw"), (40.0, "kill"), (50.0, "restart"), (60.0, "kill")])
        self.assertEqual(faults.due(clock.mission_time(1000.0)), [])  # no mission yet: nothing due
        f.append(line(record(1000.0, 19.9)))
        clock.update()
        self.assertEqual(faults.due(clock.mission_time(1000.0)), [])
        due = faults.due(clock.mission_time(1001.2))  # mission time 21.1
        self.assertEqual([a for _, a, _ in due], ["freeze", "thaw"])
        self.assertEqual(faults.due(clock.mission_time(1001.3)), [])  # popped once
        due = faults.due(clock.mission_time(1040.1))
        self.assertEqual([(a, e["vessel"]) for _, a, e in due], [("kill", 3), ("restart", 3)])
        self.assertEqual([a for _, a, _ in faults.due(clock.mission_time(1041.0))], ["kill"])
        self.assertEqual(faults.events, [])


class FleetConstants(unittest.TestCase):
    def setUp(self):
        self.saved = os.environ.get("FLOTILLA_BIN_DIR")
        constants._cache.clear()

    def tearDown(self):
        if self.saved is None:
            os.environ.pop("FLOTILLA_BIN_DIR", None)
        else:
            os.environ["FLOTILLA_BIN_DIR"] = self.saved
        constants._cache.clear()

    def use(self, name, doc):
        d = os.path.join(WORK, name)
        os.makedirs(d, exist_ok=True)
        if doc is not None:
            with open(os.path.join(d, fleet_constants.FILE_NAME), "w") as f:
                f.write(doc if isinstance(doc, str) else json.dumps(doc))
        os.environ["FLOTILLA_BIN_DIR"] = d

    def test_the_build_file_is_used_when_there_and_its_absence_is_a_usage_error(self):
        self.use("no-constants", None)
        with self.assertRaises(UsageError):
            constants.max_domain_id()
        doc = {k: 0 for k in fleet_constants.REQUIRED_KEYS}
        doc.update(max_domain_id=100, plant_participant_id=0, gateway_participant_id=5,
                   vessel_participant_id_offset=10, port_base=9000, domain_id_gain=100)
        self.use("constants", doc)
        self.assertEqual(constants.max_domain_id(), 100)
        self.assertEqual(constants.participant_ids([1, 2]), {"plant": 0, "gateway": 5, "vessel 1": 11, "vessel 2": 12})
        self.assertEqual(constants.domain_port_range(3), (9300, 9400))

    def test_a_broken_file_is_a_usage_error(self):
        self.use("broken-constants", "{not json")
        with self.assertRaises(UsageError):
            constants.max_domain_id()


class SharedMemoryPorts(unittest.TestCase):
    """The shared-memory data ports of a process start (the build's fleet constants) and which
    leftover port segments the launcher's clean-up takes as its run's."""

    def test_a_data_port_names_its_process_and_no_well_known_port_does(self):
        base = constants.constants()["shm_data_port_base"]
        per_process = constants.constants()["shm_data_ports_per_process"]
        self.assertGreater(base, 65535)  # above every UDP port
        self.assertEqual(constants.shm_data_port_owner(base + 4321 * per_process + per_process - 1), 4321)
        self.assertEqual(constants.shm_data_port_owner(base + 4322 * per_process), 4322)
        _, high = constants.domain_port_range(constants.max_domain_id())
        self.assertIsNone(constants.shm_data_port_owner(high - 1))

    def test_the_clean_up_takes_the_run_s_ports_only(self):
        base = constants.constants()["shm_data_port_base"]
        per_process = constants.constants()["shm_data_ports_per_process"]
        low, _ = constants.domain_port_range(140)
        mine, other = base + 777 * per_process, base + 778 * per_process
        names = {f"fastrtps_port{mine}", f"fastrtps_port{mine}_el", f"fastrtps_port{other}",
                 f"fastrtps_port{low + 11}", f"fastrtps_port{low + 13}", f"fastrtps_port{low + 13}_el",
                 f"fastrtps_port{low - 1}", "fastrtps_0123abcd"}
        self.assertEqual(sorted(shm._orphan_candidates(names, 140, {777})),
                         sorted([f"fastrtps_port{mine}", f"fastrtps_port{low + 11}"]))


class NamespaceHostLayout(unittest.TestCase):
    """tools/netns/namespaces.py's hosts and rules (the build's fleet constants), without making
    any namespace."""
    HOSTS = {"plant": 0, "gateway": 1, "vessel 1": 2, "vessel 2": 3, "vessel 3": 4}

    def network(self, vessels_per_host):
        module = paths.load_module("flotilla_netns_layout", paths.NETNS_MODULE)
        return module.FleetNetwork(170, self.HOSTS, vessels_per_host=vessels_per_host)

    def test_vessels_share_hosts_by_id_and_the_plant_and_gateway_keep_their_own(self):
        self.assertEqual(self.network(1).host_list, ["plant", "gw", "v1", "v2", "v3"])
        grouped = self.network(2)
        self.assertEqual(grouped.host_list, ["plant", "gw", "h1", "h2"])
        self.assertEqual(grouped.labels_on("h1"), ["vessel 1", "vessel 2"])
        self.assertEqual(grouped.exec_prefix("vessel 2"), ["ip", "netns", "exec", "flt170-h1"])
        self.assertEqual([grouped.address[f"vessel {v}"] for v in (1, 2, 3)],
                         ["10.231.170.12", "10.231.170.12", "10.231.170.14"])  # a host: its first vessel's id
        self.assertTrue(grouped.same_host(2, 3))
        self.assertFalse(grouped.same_host(3, 4))

    def test_a_link_inside_a_host_is_matched_by_the_sender_s_port_and_the_receiver_s_ports(self):
        grouped = self.network(2)
        first = 7400 + 250 * 170  # domain 170's first port (Fast DDS's default mapping)
        faults = [{"kind": "partition", "start_s": 0, "end_s": 9, "links": [[3, 2]]}]
        rules = grouped._rules_of(3, faults, [0])
        self.assertIn(f"ip saddr 10.231.170.12 udp sport {first + 160 + 3} ip daddr 10.231.170.12 "
                      f"udp dport {{ {first + 10 + 2 * 2}, {first + 11 + 2 * 2} }} counter drop "
                      f'comment "dropped 0 3 2"', rules)
        self.assertEqual(sum("drop" in r for r in rules), 1, rules)
        self.assertEqual(len(rules), 5, rules)  # one counting rule for each other process, one drop


class SubcommandTable(unittest.TestCase):
    def test_every_subcommand_parses_and_the_table_is_the_parsers(self):
        names = [m.__name__.rsplit(".", 1)[1] for m in cli.SUBCOMMANDS]
        self.assertEqual(names, ["reproduce", "run", "timing", "faults", "replay", "port_report", "discovery_report",
                                 "view"])
        parser = cli.build_parser()
        args = parser.parse_args(["run", PAPER, "--out", "/tmp/x", "--clock", "lockstep"])
        self.assertEqual((args.command, args.clock, args.func.__name__), ("run", "lockstep", "cmd_run"))
        args = parser.parse_args(["faults", "c.yaml", "--out", "/tmp/x"])
        self.assertEqual((args.domain, args.func.__name__), (150, "cmd_faults"))
        args = parser.parse_args(["discovery-report", "--out", "/tmp/x", "--sizes", "16,32"])
        self.assertEqual((args.sizes, args.domain, args.func.__name__), ("16,32", 175, "cmd_discovery_report"))


class ProcessErrorLines(unittest.TestCase):
    def test_the_last_error_lines_of_each_log_format_are_found(self):
        log = os.path.join(WORK, "gateway.log")
        with open(log, "w") as f:
            f.write("[gateway] waiting: vessels up 2/4, plant up\n"
                    "[gateway] warning: check failed: x\n"
                    "[gateway] error: fleet not up within fleet.startup_timeout_s = 30 s: vessel 2: sees 2/3 neighbours\n"
                    "[21:16:42.718] [vessel 3] [error] DDS Security: authentication refused\n"
                    "[gateway] exit 1\n")
        self.assertEqual(results.error_lines(log), [
            "fleet not up within fleet.startup_timeout_s = 30 s: vessel 2: sees 2/3 neighbours",
            "DDS Security: authentication refused"])
        self.assertEqual(results.error_lines(log, limit=1), ["DDS Security: authentication refused"])
        self.assertEqual(results.error_lines(os.path.join(WORK, "absent.log")), [])


if __name__ == "__main__":
    result = unittest.main(exit=False, verbosity=2).result
    failed = len(result.failures) + len(result.errors)
    print(f"{result.testsRun - failed} passed, {failed} failed")
    if failed:
        print(f"outputs kept in {WORK}")
    else:
        shutil.rmtree(WORK, ignore_errors=True)
    sys.exit(1 if failed else 0)
