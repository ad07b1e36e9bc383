#!/usr/bin/python3
"""Tests of the user-facing command tools/flotilla: real files, the real binaries, exit codes."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SOURCE_DIR = os.environ.get("FLOTILLA_SOURCE_DIR", os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
FLOTILLA = os.path.join(SOURCE_DIR, "tools", "flotilla")
PAPER = os.path.join(SOURCE_DIR, "configs", "paper.yaml")
HEADER = "t_s,vessel,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,x_d_m,y_d_m,psi_d_rad,tau_x_n,tau_y_n,tau_n_nm"
REQUIRED_METRICS = [
    "min_pairwise_distance_m", "max_pos_error_after_10s_m", "max_pos_error_after_30s_m",
    "max_pos_error_after_60s_m", "max_heading_error_after_10s_rad", "final_pos_error_m",
    "max_formation_error_after_10s_m", "final_distances_from_vessel1_m", "lyapunov_max_increase",
    "wall_time_s", "sim_time_s",
]


def flotilla(*args):
    return subprocess.run([FLOTILLA, *args], capture_output=True, text=True, timeout=240)


class CommandLine(unittest.TestCase):
    def test_help_on_every_level(self):
        for args in (["--help"], ["reproduce", "--help"]):
            result = flotilla(*args)
            self.assertEqual(result.returncode, 0, result.stderr)
            self.assertIn("usage", result.stdout.lower())

    def test_bad_usage_exits_2(self):
        for args in ([], ["no-such-command"], ["reproduce", PAPER, "--mode", "fast", "--out", "/tmp/x"],
                     ["reproduce", "/no/such/file.yaml", "--mode", "sampled", "--out", "/tmp/x"]):
            result = flotilla(*args)
            self.assertEqual(result.returncode, 2, (args, result.stdout, result.stderr))

    def test_bad_config_names_file_and_key_and_exits_2(self):
        with tempfile.TemporaryDirectory() as tmp:
            bad = os.path.join(tmp, "bad.yaml")
            with open(PAPER) as source, open(bad, "w") as target:
                target.write(source.read().replace("duration_s: 120.0", "duration_s: -5.0", 1))
            result = flotilla("reproduce", bad, "--mode", "sampled", "--out", os.path.join(tmp, "out"))
            self.assertEqual(result.returncode, 2, result.stderr)
            self.assertIn(bad, result.stderr)
            self.assertIn("duration_s", result.stderr)
            self.assertFalse(os.path.exists(os.path.join(tmp, "out", "trajectory.csv")))

    def test_sampled_reproduction_writes_every_output(self):
        with tempfile.TemporaryDirectory() as out:
            result = flotilla("reproduce", PAPER, "--mode", "sampled", "--out", out)
            self.assertEqual(result.returncode, 0, result.stderr)
            with open(os.path.join(out, "trajectory.csv")) as f:
                lines = f.read().splitlines()
            self.assertEqual(lines[0], HEADER)
            self.assertEqual(len(lines) - 1, 4 * 241)  # 4 vessels, every 0.5 s over 120 s
            self.assertEqual([int(l.split(",")[1]) for l in lines[1:5]], [1, 2, 3, 4])
            with open(os.path.join(out, "metrics.json")) as f:
                metrics = json.load(f)
            for name in REQUIRED_METRICS:
                self.assertIn(name, metrics)
            self.assertTrue(metrics["pass"])
            self.assertGreaterEqual(metrics["min_pairwise_distance_m"], 3.5)
            for figure in ("fig1_paths.png", "fig2_vessel1_errors.png", "fig3_velocity_norms.png",
                           "fig4_distances_from_vessel1.png"):
                with open(os.path.join(out, figure), "rb") as f:
                    self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", figure)

    def test_the_continuous_integrator_is_passed_through(self):
        steps = {}
        for integrator in (None, "dopri5"):
            with tempfile.TemporaryDirectory() as out:
                extra = ["--integrator", integrator] if integrator else []
                result = flotilla("reproduce", PAPER, "--mode", "continuous", "--out", out, "--no-plots",
                                  "--set", "duration_s=2.0", *extra)
                # 1: the paper's checks need windows after 10 s, which a 2 s run leaves empty
                self.assertIn(result.returncode, (0, 1), result.stderr)
                with open(os.path.join(out, "metrics.json")) as f:
                    metrics = json.load(f)
                steps[integrator] = (metrics["exponential_steps"], metrics["integrator_switches"])
        # the default hands the stiff stretch (from about 0.4 s) to the exponential method
        self.assertGreater(steps[None][0], 0)
        self.assertEqual(steps[None][1], 1)
        self.assertEqual(steps["dopri5"], (0, 0))
        with tempfile.TemporaryDirectory() as out:
            result = flotilla("reproduce", PAPER, "--mode", "continuous", "--out", out, "--integrator", "euler")
            self.assertEqual(result.returncode, 2)
            self.assertIn("--integrator", result.stderr)

    def test_a_missed_check_exits_1(self):
        with tempfile.TemporaryDirectory() as out:
            result = flotilla("reproduce", PAPER, "--mode", "sampled", "--out", out, "--no-plots",
                              "--set", "checks.sampled.max_pos_error_after_30s_m.max=1.0e-9")
            self.assertEqual(result.returncode, 1, result.stderr)
            with open(os.path.join(out, "metrics.json")) as f:
                metrics = json.load(f)
            self.assertFalse(metrics["pass"])


if __name__ == "__main__":
    result = unittest.main(exit=False, verbosity=2).result
    failed = len(result.failures) + len(result.errors)
    print(f"{result.testsRun - failed} passed, {failed} failed")
    sys.exit(1 if failed else 0)
