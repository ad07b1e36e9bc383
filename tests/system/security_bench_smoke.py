#!/usr/bin/python3
"""tools/security/protection_cost.py in brief (tools/security/README.md, governance section): security
off and the default governance, 1 s each on UDP, one pass: both rows measured and answered, the CSV
beside the JSON, the CPU of both processes counted; a bad argument is a usage error (exit 2).
Domain 194."""
import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from system_test_support import SOURCE_DIR, describe, main  # noqa: E402

BIN_DIR = os.environ.get("FLOTILLA_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
TOOL = os.path.join(SOURCE_DIR, "tools", "security", "protection_cost.py")
WORK = tempfile.mkdtemp(prefix="flotilla-security-bench-smoke-")


def protection_cost(*extra, timeout=120):
    return subprocess.run([sys.executable, TOOL, "--bin-dir", BIN_DIR, "--domain", "194", *extra],
                          capture_output=True, text=True, timeout=timeout)


class ProtectionCost(unittest.TestCase):
    def test_off_and_default_are_both_measured_and_answered(self):
        out = os.path.join(WORK, "out")
        result = protection_cost("--out", out, "--duration", "1", "--variants", "off,default", "--transports", "udp",
                                 "--passes", "1")
        self.assertEqual(result.returncode, 0, describe(result))
        with open(os.path.join(out, "protection_cost.json")) as f:
            report = json.load(f)
        rows = {(r["variant"], r["transport"]): r for r in report["rows"]}
        self.assertEqual(sorted(rows), [("default", "udp"), ("off", "udp")], report)
        for key, row in rows.items():
            self.assertGreater(row["answered"], 0, (key, row))
            self.assertLessEqual(row["answered"], row["sent"], (key, row))
            self.assertGreater(row["p50_us"], 0, (key, row))
            self.assertLessEqual(row["p50_us"], row["p99_us"], (key, row))
            self.assertGreater(row["pong_cpu_s"], 0, (key, row))
            self.assertGreater(row["ping_cpu_s"], 0, (key, row))
        self.assertEqual((rows[("default", "udp")]["metadata"], rows[("default", "udp")]["data"]), ("ENCRYPT", "ENCRYPT"))
        self.assertEqual(len(report["median"]), 2, report)
        with open(os.path.join(out, "protection_cost.csv"), newline="") as f:
            passes = sorted((r["variant"], r["pass"]) for r in csv.DictReader(f))
        self.assertEqual(passes, [("default", "1"), ("default", "median"), ("off", "1"), ("off", "median")])
        self.assertIn("[2/2] pass 1", result.stdout, describe(result))

    def test_a_bad_variant_or_transport_is_a_usage_error(self):
        for extra, said in ((["--variants", "off,loud"], "--variants"), (["--transports", "tcp"], "--transports"),
                            (["--duration", "0"], "--duration")):
            result = protection_cost("--out", os.path.join(WORK, "bad"), *extra, timeout=30)
            self.assertEqual(result.returncode, 2, describe(result))
            self.assertIn(said, result.stderr, describe(result))
        self.assertFalse(os.path.exists(os.path.join(WORK, "bad")))


if __name__ == "__main__":
    main(WORK)
