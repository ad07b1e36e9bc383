"""A vessel built for a ship: `-DFLOTILLA_HARNESS=OFF` gives a flotilla-vessel with nothing of the
simulation harness (harness/) linked in, checked on its symbols against the normal build's; it
refuses the lockstep clock with a clear line, and it flies the paper's scenario in real time with
the normal plant and gateway (tools/flotilla run, the paper's checks)."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR  # noqa: E402

BIN_DIR = os.environ.get("FLOTILLA_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
FLIGHT_BUILD = os.path.join(os.path.dirname(BIN_DIR.rstrip("/")), "..", "build-flight")
WORK = tempfile.mkdtemp(prefix="flotilla-flight-")
# Types and functions only the harness defines (harness/*.hpp).
HARNESS_SYMBOLS = ("LockstepGate", "LockstepLinkFaults", "NetworkFaultSchedule", "FaultTable", "FaultInjectionTransport",
                   "make_vessel_harness", "enable_fault_injection")


def harness_symbols(binary):
    out = subprocess.run(["nm", "-C", binary], capture_output=True, text=True, check=True).stdout
    return sorted({s for s in HARNESS_SYMBOLS for line in out.splitlines() if s in line})


class FlightBuild(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        build = os.path.abspath(FLIGHT_BUILD)
        configure = subprocess.run(["cmake", "-S", SOURCE_DIR, "-B", build, "-DFLOTILLA_HARNESS=OFF",
                                    "-DFLOTILLA_BUILD_BENCHMARKS=OFF", "-DCMAKE_BUILD_TYPE=RelWithDebInfo"],
                                   capture_output=True, text=True)
        assert configure.returncode == 0, support.describe(configure)
        built = subprocess.run(["cmake", "--build", build, "--target", "flotilla-vessel", "-j2"],
                               capture_output=True, text=True)
        assert built.returncode == 0, support.describe(built)
        # The fleet: the normal plant, gateway and tools, this vessel.
        cls.bin = os.path.join(WORK, "bin")
        shutil.copytree(BIN_DIR, cls.bin)
        shutil.copy2(os.path.join(build, "bin", "flotilla-vessel"), os.path.join(cls.bin, "flotilla-vessel"))

    def test_a_the_flight_vessel_contains_nothing_of_the_harness(self):
        normal = harness_symbols(os.path.join(BIN_DIR, "flotilla-vessel"))
        self.assertGreaterEqual(len(normal), 4, f"the check must see the harness in the normal build: {normal}")
        self.assertEqual(harness_symbols(os.path.join(self.bin, "flotilla-vessel")), [])

    def test_b_it_refuses_the_lockstep_clock(self):
        r = subprocess.run([os.path.join(self.bin, "flotilla-vessel"), "--scenario", PAPER, "--vessel-id", "1",
                            "--clock", "lockstep", "--domain", "171", "--set", "fleet.security=off"],
                           capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 2, support.describe(r))
        self.assertIn("FLOTILLA_HARNESS=OFF", r.stderr)
        self.assertIn("lockstep", r.stderr)

    def test_c_it_flies_the_paper_scenario_in_real_time(self):
        out = os.path.join(WORK, "paper")
        env = dict(os.environ, FLOTILLA_BIN_DIR=self.bin)
        r = subprocess.run([FLOTILLA, "run", PAPER, "--out", out, "--domain", "172", "--no-plots"],
                           capture_output=True, text=True, env=env, timeout=400)
        self.assertEqual(r.returncode, 0, support.describe(r))
        with open(os.path.join(out, "metrics.json")) as f:
            metrics = json.load(f)
        failed = [c for c in metrics.get("checks", []) if not c.get("pass")]
        self.assertEqual(failed, [], metrics.get("checks"))
        self.assertGreater(len(metrics.get("checks", [])), 0)
        self.assertTrue(metrics["pass"])
        with open(os.path.join(out, "logs", "vessel-1.log"), errors="replace") as f:
            self.assertIn("simulation harness absent", f.read())
        print(f"\n  flight vessels, paper scenario in real time: {metrics.get('max_pos_error_after_30s_m')} m max "
              f"position error after 30 s", file=sys.stderr)


if __name__ == "__main__":
    support.main(WORK)
