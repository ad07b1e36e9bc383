"""The control core on a bare-metal Cortex-M7 (port/cortex-m7), run in QEMU: the cross toolchain
and the emulator installed here if missing (they are the tests' only, not the run's); the port's
own checks (a heap refused at link, the replay bit-equal on a synthetic record); a vessel's record
of a real lockstep fleet run replayed on the Cortex-M7 bit for bit (tools/flotilla replay --target
cortex-m7); and the footprint report (tools/flotilla port-report) with flash, RAM, stack, no heap
and the step's instruction count."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-port-")
PACKAGES = ("gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "libstdc++-arm-none-eabi-newlib", "qemu-system-arm")
M7_BUILD = os.path.join(SOURCE_DIR, "build-cortex-m7")


def install_missing_packages():
    why = support.install_debian_packages(PACKAGES, "the Cortex-M7 tests")
    if why:
        raise RuntimeError(why)


class CortexM7(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        install_missing_packages()
        cls.run_dir = os.path.join(WORK, "lockstep")
        r = subprocess.run([FLOTILLA, "run", PAPER, "--out", cls.run_dir, "--clock", "lockstep", "--duration", "30",
                            "--no-plots", "--domain", "173"], capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, support.describe(r)

    def test_a_a_vessels_fleet_record_replays_bit_for_bit_on_the_cortex_m7(self):
        out = os.path.join(WORK, "replay-m7")
        r = subprocess.run([FLOTILLA, "replay", self.run_dir, "--vessel", "3", "--target", "cortex-m7", "--out", out],
                           capture_output=True, text=True, timeout=1200)
        self.assertEqual(r.returncode, 0, support.describe(r))
        with open(os.path.join(out, "replay.json")) as f:
            replay = json.load(f)
        self.assertEqual(replay["target"], "cortex-m7")
        self.assertGreater(replay["ticks"], 2900)  # 30 s at 100 Hz, and the waiting ticks before
        self.assertEqual(replay["ticks_matched"], replay["ticks"])
        self.assertIsNone(replay["first_difference"])
        self.assertEqual(replay["max_relative_difference"]["tau_n"], 0)
        print(f"\n  Cortex-M7 in QEMU: {replay['ticks_matched']} of {replay['ticks']} ticks bit-equal", file=sys.stderr)

    def test_b_the_ports_own_checks_pass(self):
        # The heap probe must be refused at link, the replay image accepted, a synthetic record bit-equal.
        r = subprocess.run(["ctest", "--test-dir", M7_BUILD, "--output-on-failure"], capture_output=True, text=True,
                           timeout=900)
        self.assertEqual(r.returncode, 0, support.describe(r))
        self.assertIn("port_no_heap_check_rejects_malloc", r.stdout)

    def test_c_the_footprint_report(self):
        out = os.path.join(WORK, "port-report")
        r = subprocess.run([FLOTILLA, "port-report", "--out", out, "--record",
                            os.path.join(self.run_dir, "records", "vessel-1.flrc")],
                           capture_output=True, text=True, timeout=1200)
        self.assertEqual(r.returncode, 0, support.describe(r))
        with open(os.path.join(out, "footprint.json")) as f:
            footprint = json.load(f)
        self.assertEqual(footprint["heap_bytes"], 0)
        self.assertGreater(footprint["flash_bytes"], 10_000)
        self.assertGreater(footprint["ram_bytes"], 1_000)
        self.assertGreater(footprint["stack_bytes"], 500)
        steps = footprint["instructions_per_step"]
        self.assertGreater(steps["mean"], 1000)
        self.assertGreaterEqual(steps["max"], steps["mean"])
        self.assertIn("not cycle-exact", json.dumps(footprint))
        print(f"  footprint: flash {footprint['flash_bytes']} B, RAM {footprint['ram_bytes']} B, stack "
              f"{footprint['stack_bytes']} B, heap 0, {steps['mean']} instructions per step (mean)", file=sys.stderr)


if __name__ == "__main__":
    support.main(WORK)
