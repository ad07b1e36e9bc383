#!/usr/bin/python3
"""The gateway's MCAP recording (`tools/flotilla run --mcap`, gateway/README.md), read back by an
independent reader: Foxglove's own npm packages (@mcap/core, @foxglove/omgidl-serialization;
tests/system/mcap_reader/), installed by this test with npm from the committed lock file (and
Debian's nodejs and npm if the machine has no npm).

A 20 s run of the paper's fleet (DDS Security on, real time) with --mcap. Asserted: the reader's
indexed pass (every CRC checked) and its streaming pass read the whole file; four schemas, each an
OMG IDL schema ("omgidl") of one of the recorded types, and five channels with message encoding
"cdr"; the messages per topic are the same by the summary's statistics, by the indexed pass, by
the streaming pass, and in the gateway's own log line; NavState and Telemetry counts equal the
gateway's nav_samples and telemetry_samples; every NavState, Telemetry and PlantTruth decodes with
the schema, from every vessel; each vessel's newest truth, decoded, equals the last trajectory.csv
row of that vessel in every field the two share (exactly: both are the same doubles); the last
FormationCommand decodes as the stopped mission of 4 vessels and 20 s. Then the gateway killed
and restarted (GatewayLostRecording, below). DDS domains 195, 196.
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR, describe  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-mcap-test-")
BUILD_DIR = os.path.dirname(os.path.abspath(os.environ.get("FLOTILLA_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))))
READER_SOURCE = os.path.join(SOURCE_DIR, "tests", "system", "mcap_reader")
READER_DIR = os.path.join(BUILD_DIR, "mcap_reader")
DURATION_S = 20
TOPICS = ["flotilla/formation", "flotilla/truth", "flotilla/truth_replay", "flotilla/telemetry", "flotilla/nav"]
TYPES = ["flotilla::msg::FormationCommand", "flotilla::msg::PlantTruth", "flotilla::msg::Telemetry",
         "flotilla::msg::NavState"]


def install_reader():
    """The reader and its npm packages in BUILD_DIR/mcap_reader (npm ci: the lock file's versions)."""
    if shutil.which("npm") is None:
        why = support.install_debian_packages(["nodejs", "npm"], "the MCAP reader")
        if why:
            raise RuntimeError(why)
    os.makedirs(READER_DIR, exist_ok=True)
    for name in ("package.json", "package-lock.json", "read_mcap.mjs"):
        shutil.copy(os.path.join(READER_SOURCE, name), READER_DIR)
    r = subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=READER_DIR, capture_output=True, text=True,
                       timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"npm ci in {READER_DIR}: {describe(r)}")


def read_mcap(path, *flags):
    """The reader's JSON (None if it failed) and its CompletedProcess."""
    r = subprocess.run(["node", os.path.join(READER_DIR, "read_mcap.mjs"), path, *flags], capture_output=True,
                       text=True, timeout=600)
    return (json.loads(r.stdout) if r.returncode == 0 else None), r


def gateway_counts(log):
    """The gateway's own count per topic: its line 'mcap: wrote PATH: topic N, topic N, ...'."""
    with open(log) as f:
        lines = [line for line in f if "mcap: wrote" in line]
    if not lines:
        return None
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"(flotilla/\S+) (\d+)", lines[-1].split(": ", 2)[2])}


class McapRecording(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        install_reader()
        cls.out = os.path.join(WORK, "paper")
        cls.fleet = subprocess.run([FLOTILLA, "run", PAPER, "--out", cls.out, "--duration", str(DURATION_S), "--mcap",
                                  "--no-plots", "--domain", "195"], capture_output=True, text=True, timeout=600)
        cls.mcap = os.path.join(cls.out, "run.mcap")
        cls.result, cls.read = read_mcap(cls.mcap)
        with open(os.path.join(cls.out, "metrics.json")) as f:
            cls.metrics = json.load(f)

    def setUp(self):
        self.assertEqual(self.fleet.returncode, 0, describe(self.fleet))
        self.assertIsNotNone(self.result, describe(self.read))

    def test_a_both_readers_read_the_whole_file(self):
        self.assertTrue(self.result["stream_done"], self.result["stream_records"])
        self.assertGreaterEqual(self.result["chunk_indexes"], 1)
        self.assertEqual(self.result["statistics"]["chunk_count"], self.result["chunk_indexes"])
        self.assertEqual(self.result["stream_records"]["Message"], self.result["statistics"]["message_count"])
        self.assertEqual(self.result["stream_records"]["Footer"], 1)

    def test_b_schemas_are_the_idl_and_channels_cdr(self):
        self.assertEqual([s["name"] for s in self.result["schemas"]], TYPES)
        self.assertEqual({s["encoding"] for s in self.result["schemas"]}, {"omgidl"})
        with open(os.path.join(SOURCE_DIR, "idl", "flotilla.idl"), "rb") as f:
            idl_bytes = len(f.read())
        self.assertEqual({s["bytes"] for s in self.result["schemas"]}, {idl_bytes})
        self.assertEqual([c["topic"] for c in self.result["channels"]], TOPICS)
        self.assertEqual({c["message_encoding"] for c in self.result["channels"]}, {"cdr"})

    def test_c_counts_per_topic_agree_everywhere(self):
        logged = gateway_counts(os.path.join(self.out, "logs", "gateway.log"))
        self.assertIsNotNone(logged, "no 'mcap: wrote' line in the gateway's log")
        self.assertEqual(sorted(logged), sorted(TOPICS))
        by_id = {c["id"]: c["topic"] for c in self.result["channels"]}
        statistics = {by_id[int(k)]: v for k, v in self.result["statistics"]["channel_message_counts"].items()}
        for topic in TOPICS:
            with self.subTest(topic=topic):
                self.assertEqual(statistics.get(topic, 0), logged[topic])
                self.assertEqual(self.result["indexed"].get(topic, 0), logged[topic])
                self.assertEqual(self.result["stream"].get(topic, 0), logged[topic])
        self.assertEqual(self.result["statistics"]["message_count"], sum(logged.values()))
        self.assertEqual(logged["flotilla/nav"], self.metrics["nav_samples"])
        self.assertEqual(logged["flotilla/telemetry"], self.metrics["telemetry_samples"])
        self.assertGreaterEqual(logged["flotilla/truth"], 4 * (DURATION_S * 100 + 1))  # every tick of every vessel

    def test_d_every_message_decodes_from_every_vessel(self):
        for topic in ("flotilla/nav", "flotilla/telemetry", "flotilla/truth"):
            with self.subTest(topic=topic):
                decoded = self.result["topics"][topic]
                self.assertEqual(decoded["decoded"], self.result["indexed"][topic])
                self.assertEqual(sorted(decoded["vessels"]), ["1", "2", "3", "4"])

    def test_e_the_decoded_truth_is_the_trajectory(self):
        with open(os.path.join(self.out, "trajectory.csv")) as f:
            rows = list(csv.DictReader(f))
        final = {row["vessel"]: row for row in rows if float(row["t_s"]) == float(rows[-1]["t_s"])}
        self.assertEqual(sorted(final), ["1", "2", "3", "4"])
        for vessel, row in final.items():
            truth = self.result["topics"]["flotilla/truth"]["last"][vessel]
            with self.subTest(vessel=vessel):
                self.assertEqual(int(truth["seq"]), DURATION_S * 100)
                self.assertEqual(truth["stamp_s"], float(row["t_s"]))
                self.assertEqual(truth["eta"], [float(row[k]) for k in ("x_m", "y_m", "psi_rad")])
                self.assertEqual(truth["nu"], [float(row[k]) for k in ("u_mps", "v_mps", "r_radps")])
                self.assertEqual(truth["tau_applied"], [float(row[k]) for k in ("tau_x_n", "tau_y_n", "tau_n_nm")])

    def test_f_the_last_formation_command_is_the_stopped_mission(self):
        command = self.result["topics"]["flotilla/formation"]["last"]["0"]
        self.assertEqual((command["mission_state"], command["vessel_count"], command["duration_s"]), (2, 4, DURATION_S))
        self.assertEqual(command["epoch"], 3)


class GatewayLostRecording(unittest.TestCase):
    """The gateway SIGKILLed at 4 s of a 12 s run and restarted at 7 s: the killed gateway's
    run.mcap has no summary, but its closed chunks (at most 1 s of log time each) read from the
    start; the rejoined gateway records into run-2.mcap, whole, with the ticks it missed on
    flotilla/truth_replay."""
    LOSS = (4.0, 7.0)

    @classmethod
    def setUpClass(cls):
        install_reader()
        scenario = os.path.join(WORK, "gateway_lost.yaml")
        with open(PAPER) as src, open(scenario, "w") as dst:
            dst.write(src.read() + f"faults:\n  - {{kind: stop_gateway, start_s: {cls.LOSS[0]}, end_s: {cls.LOSS[1]}}}\n")
        cls.out = os.path.join(WORK, "gateway-lost")
        cls.fleet = subprocess.run([FLOTILLA, "run", scenario, "--out", cls.out, "--duration", "12", "--mcap",
                                    "--no-plots", "--domain", "196"], capture_output=True, text=True, timeout=600)
        cls.killed, cls.killed_read = read_mcap(os.path.join(cls.out, "run.mcap"), "--stream-only")
        cls.rejoined, cls.rejoined_read = read_mcap(os.path.join(cls.out, "run-2.mcap"))

    def test_the_killed_gateways_file_reads_up_to_its_last_closed_chunk(self):
        self.assertEqual(self.fleet.returncode, 0, describe(self.fleet))
        self.assertIsNotNone(self.killed, describe(self.killed_read))
        self.assertFalse(self.killed["stream_done"])  # no footer: the writer was killed
        newest = min(int(v["seq"]) for v in self.killed["stream_topics"]["flotilla/truth"]["last"].values())
        self.assertGreaterEqual(newest, (self.LOSS[0] - 1.2) * 100)  # what was lost: the open chunk, <= 1 s
        self.assertLessEqual(newest, self.LOSS[0] * 100 + 50)

    def test_the_rejoined_gateway_records_a_whole_file_of_its_own(self):
        self.assertEqual(self.fleet.returncode, 0, describe(self.fleet))
        self.assertIsNotNone(self.rejoined, describe(self.rejoined_read))
        self.assertTrue(self.rejoined["stream_done"])
        logged = gateway_counts(os.path.join(self.out, "logs", "gateway.restart1.log"))
        self.assertIsNotNone(logged)
        self.assertEqual(self.rejoined["indexed"], {t: n for t, n in logged.items() if n > 0})
        self.assertGreater(logged["flotilla/truth_replay"], 0)
        truth = self.rejoined["topics"]["flotilla/truth"]["last"]
        self.assertEqual({int(v["seq"]) for v in truth.values()}, {1200})


if __name__ == "__main__":
    support.main(WORK)
