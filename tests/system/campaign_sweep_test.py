#!/usr/bin/python3
"""Sweeps and the survival envelope of `tools/flotilla faults`, without a fleet (fast).

Asserted: $x substitution and its arithmetic (ast, no eval); `vessels:` with `count:` expanded
into one fault per vessel; the faults a value makes empty left out of that point but still judged
as its windows; the envelope of synthetic per-point results (monotone, all passed, none passed,
and a pass above the first failure); the mode-transition rate and the lost-vessel figure on a
synthetic run folder (trajectory.csv with NaN and inf rows, modes.csv, metrics.json with and
without lost_vessels), NaN figures failing their rules, and verdicts.md saying why;
envelope.json/.md/.png and tools/plots/plot_envelope.py with --before; a bad sweep and $x
outside a sweep exiting 2 with the key named and nothing started; `--check` on
configs/campaigns/envelope.yaml listing every point (it runs build/bin/flotilla-scenario-info).
The CSV headers are read from the sources that write them (common/results/run_recorder.hpp,
gateway/recording/telemetry_log.hpp).
"""
import contextlib
import csv
import importlib.machinery
import importlib.util
import io
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR, describe  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-campaign-sweep-test-")
ENVELOPE_CAMPAIGN = os.path.join(SOURCE_DIR, "configs", "campaigns", "envelope.yaml")
PLOT_ENVELOPE = os.path.join(SOURCE_DIR, "tools", "plots", "plot_envelope.py")


def load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


campaign = load("campaign_under_test", os.path.join(SOURCE_DIR, "tools", "faults", "campaign.py"))
plotter = load("plot_envelope_under_test", PLOT_ENVELOPE)


def header(source, constant):
    """A C++ string constant (adjacent literals joined) of a source file."""
    with open(os.path.join(SOURCE_DIR, source)) as f:
        text = f.read()
    m = re.search(constant + r'\s*=\s*((?:"[^"]*"\s*)+);', text)
    assert m, f"{constant} not found in {source}"
    return "".join(re.findall(r'"([^"]*)"', m.group(1)))


TRAJECTORY_HEADER = header("common/results/run_recorder.hpp", "kTrajectoryHeader")
MODES_HEADER = header("gateway/recording/telemetry_log.hpp", "kModesHeader")
OFFSETS = {1: (0.0, 0.0), 2: (0.0, 6.0), 3: (6.0, 0.0), 4: (6.0, 6.0)}


def write_campaign(name, cases_yaml):
    path = os.path.join(WORK, name)
    with open(path, "w") as f:
        f.write(f"name: {os.path.splitext(name)[0]}\nscenario: {PAPER}\ncases:\n{cases_yaml}")
    return path


def write_run(run_dir, nan_vessel=None, nan_from=None, nan_until=math.inf, inf_vessel=None, inf_at=None,
              metrics_extra=None, modes=(), duration=30.0, step=0.2):
    """A run folder: trajectory.csv (4 vessels 2 cm off their slots, a vessel's state NaN in
    [nan_from, nan_until], another's u inf at inf_at), modes.csv, metrics.json."""
    os.makedirs(run_dir, exist_ok=True)
    columns = TRAJECTORY_HEADER.split(",")
    with open(os.path.join(run_dir, "trajectory.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for k in range(int(round(duration / step)) + 1):
            t = round(k * step, 6)
            for v, (ox, oy) in OFFSETS.items():
                row = {"t_s": f"{t:.6f}", "vessel": v, "x_m": t + ox + 0.02, "y_m": oy, "psi_rad": 0.0,
                       "u_mps": 1.0, "v_mps": 0.0, "r_radps": 0.0, "x_d_m": t + ox, "y_d_m": oy, "psi_d_rad": 0.0,
                       "tau_x_n": 1.0, "tau_y_n": 0.0, "tau_n_nm": 0.0}
                if v == nan_vessel and nan_from - 1e-9 <= t <= nan_until + 1e-9:
                    for key in ("x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps", "tau_x_n"):
                        row[key] = "nan" if key != "y_m" else "-nan"  # printf's spellings
                if v == inf_vessel and abs(t - inf_at) < 1e-9:
                    row["u_mps"] = "inf"
                w.writerow([row[c] for c in columns])
    with open(os.path.join(run_dir, "modes.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(MODES_HEADER.split(","))
        for t, vessel, a, b, reason in modes:
            w.writerow([f"{t:.6f}", vessel, a, b, reason])
    metrics = {"scenario": "synthetic", "info": {"complete": "true"},
               "min_pairwise_distance_m": None if nan_vessel else 6.0, "checks": [], "pass": True}
    metrics.update(metrics_extra or {})
    with open(os.path.join(run_dir, "metrics.json"), "w") as f:
        json.dump(metrics, f)


def result(case, value, ok, rules=(), err=0.02, sep=5.0, lost=()):
    """A synthetic result of one sweep point, as tools/flotilla faults makes it."""
    return {"case": f"{case}@{campaign.value_text(value)}", "sweep": case, "sweep_value": value, "pass": ok,
            "run_exit_code": 0, "run_completed": True, "rules": list(rules),
            "figures": {"min_separation_m": sep, "max_error_during_fault_m": err, "max_error_after_fault_m": err,
                        "max_error_after_convergence_m": err, "recovery_time_s": 0.0 if ok else math.inf,
                        "detection_latency_s": None, "back_to_nominal_s": None, "mode_timeline": [],
                        "fault_windows": [], "transitions_per_vessel_per_s": 0.0, "lost_vessels": list(lost)}}


class Substitution(unittest.TestCase):
    def test_arithmetic_takes_numbers_and_the_four_operations_only(self):
        self.assertEqual(campaign.arithmetic("20 + 5"), 25)
        self.assertEqual(campaign.arithmetic("(1 + 2) * 3 / 2"), 4.5)
        self.assertEqual(campaign.arithmetic("-3 + +1"), -2)
        self.assertEqual(campaign.arithmetic("20 - 0.5"), 19.5)
        for text in ("vessel_2", "2 ** 3", "abs(-2)", "__import__('os').getpid()", "[1, 2]", "1 if 1 else 2",
                     "True + 1", "'a' * 2", "", "(1 + 2"):
            self.assertIsNone(campaign.arithmetic(text), text)

    def test_substitute_puts_the_value_in_every_string_and_computes_arithmetic(self):
        doc = {"a": "$x", "b": "20 + $x", "c": ["vessel_$x", 3, "($x + 1) * 2"], "d": "no variable", "e": 7}
        self.assertEqual(campaign.substitute(doc, 2), {"a": 2, "b": 22, "c": ["vessel_2", 3, 6],
                                                       "d": "no variable", "e": 7})
        out = campaign.substitute(doc, 0.1)
        self.assertIsInstance(out["a"], float)
        self.assertEqual(out["a"], 0.1)
        ten = campaign.substitute("$x", 10.0)  # the number itself, not its text read back
        self.assertIsInstance(ten, float)
        self.assertEqual(ten, 10.0)
        self.assertAlmostEqual(out["b"], 20.1)
        self.assertEqual(out["c"][0], "vessel_0.1")
        self.assertEqual(campaign.substitute("$x / 4", 10.0), 2.5)
        self.assertEqual(campaign.substitute("$x / 4", 10.0, "f.yaml: cases[0]", "faults[0].end_s"), 2.5)
        with self.assertRaises(campaign.CampaignError) as cm:
            campaign.substitute({"end_s": "10 / $x"}, 0, "f.yaml: cases[2]", "faults[0]")
        self.assertIn("f.yaml: cases[2].faults[0].end_s: '10 / $x' is '10 / 0', a division by zero", str(cm.exception))

    def test_values_are_named_compactly(self):
        self.assertEqual([campaign.value_text(v) for v in (0.1, 10.0, 3, 2.5, 0, 0.0, 1e-05)],
                         ["0.1", "10", "3", "2.5", "0", "0", "1e-05"])

    def test_a_sweep_case_becomes_one_case_per_value(self):
        path = write_campaign("subst.yaml", """\
  - name: loss
    duration_s: 70
    set: {fleet.nav_timeout_ms: "100 + $x * 100"}
    sweep: {parameter: loss probability, values: [0, 0.1, 0.5]}
    faults:
      - {kind: loss, start_s: 20, end_s: 40, links: [{from: plant, to: vessels}], params: {probability: $x}}
    verdict: {min_separation_m: "1 + $x", max_error_after_fault_m: 0.1, recovery_within_s: 30}
  - name: plain
    duration_s: 10
    faults: []
    verdict: {min_separation_m: 3}
""")
        plan = campaign.load_campaign(path)
        self.assertEqual([c["name"] for c in plan["cases"]], ["loss@0", "loss@0.1", "loss@0.5", "plain"])
        self.assertEqual([c["dir"] for c in plan["cases"]],
                         [os.path.join("loss", "x=0"), os.path.join("loss", "x=0.1"), os.path.join("loss", "x=0.5"),
                          "plain"])
        p = {c["name"]: c for c in plan["cases"]}
        self.assertEqual(p["loss@0.5"]["faults"][0]["params"]["probability"], 0.5)
        self.assertEqual(p["loss@0.5"]["set"], {"fleet.nav_timeout_ms": 150.0})
        self.assertEqual(p["loss@0.5"]["verdict"]["min_separation_m"], 1.5)
        self.assertEqual((p["loss@0.1"]["sweep"], p["loss@0.1"]["sweep_value"]), ("loss", 0.1))
        self.assertNotIn("sweep", p["plain"])
        self.assertEqual(plan["sweeps"], [{"parameter": "loss probability", "unit": "", "values": [0, 0.1, 0.5],
                                           "case": "loss", "points": ["loss@0", "loss@0.1", "loss@0.5"]}])


class Expansion(unittest.TestCase):
    def test_vessels_with_count_expand_into_the_first_count_vessels(self):
        faults = [{"kind": "kill_vessel", "vessels": [3, 1, 2, 4], "count": 2, "start_s": 30, "end_s": 35},
                  {"kind": "freeze_plant", "start_s": 50, "end_s": 51}]
        out, left_out = campaign.expand_faults("f.yaml: cases[0]", faults)
        self.assertEqual(out, [{"kind": "kill_vessel", "vessel": 3, "start_s": 30, "end_s": 35},
                               {"kind": "kill_vessel", "vessel": 1, "start_s": 30, "end_s": 35},
                               {"kind": "freeze_plant", "start_s": 50, "end_s": 51}])
        self.assertEqual(list(out[0]), ["kind", "vessel", "start_s", "end_s"])  # vessel in the place of vessels
        self.assertEqual(left_out, [])

    def test_without_count_every_vessel_listed_and_count_0_none(self):
        out, _ = campaign.expand_faults("f", [{"kind": "sensor_dropout", "vessels": [1, 2, 3], "start_s": 5,
                                               "end_s": 6}])
        self.assertEqual([f["vessel"] for f in out], [1, 2, 3])
        out, left_out = campaign.expand_faults("f", [{"kind": "kill_vessel", "vessels": [1, 2], "count": 0,
                                                      "start_s": 5, "end_s": 6}])
        self.assertEqual(out, [])
        self.assertEqual(left_out, [{"kind": "kill_vessel", "start_s": 5, "end_s": 6}])

    def test_bad_expansions_name_the_key(self):
        for entry, needle in (
                ({"kind": "kill_vessel", "count": 2, "start_s": 1}, "f: cases[0].faults[0].count: without vessels"),
                ({"kind": "kill_vessel", "vessel": 1, "vessels": [2], "start_s": 1}, "faults[0].vessels: with vessel"),
                ({"kind": "kill_vessel", "vessels": [1, 2], "count": 3, "start_s": 1},
                 "faults[0].count: 3; allowed: a whole number in [0, 2]"),
                ({"kind": "kill_vessel", "vessels": [1, 2], "count": 1.5, "start_s": 1}, "faults[0].count: 1.5"),
                ({"kind": "kill_vessel", "vessels": [], "start_s": 1}, "faults[0].vessels: []"),
                ({"kind": "kill_vessel", "vessels": [1, 1], "start_s": 1}, "faults[0].vessels: [1, 1]")):
            with self.assertRaises(campaign.CampaignError, msg=entry) as cm:
                campaign.expand_faults("f: cases[0]", [entry])
            self.assertIn(needle, str(cm.exception))

    def test_count_from_the_sweep_value(self):
        path = write_campaign("count.yaml", """\
  - name: restarts
    duration_s: 80
    sweep: {parameter: vessels killed, unit: vessels, values: [1, 3]}
    faults:
      - {kind: kill_vessel, vessels: [1, 2, 3, 4], count: $x, start_s: 30, end_s: 35}
    verdict: {min_separation_m: 1.0}
""")
        p = {c["name"]: c for c in campaign.load_campaign(path)["cases"]}
        self.assertEqual([f["vessel"] for f in p["restarts@1"]["faults"]], [1])
        self.assertEqual([f["vessel"] for f in p["restarts@3"]["faults"]], [1, 2, 3])
        self.assertTrue(all("count" not in f and "vessels" not in f for f in p["restarts@3"]["faults"]))


class EmptyFaults(unittest.TestCase):
    def test_empty_fault(self):
        loss = {"kind": "loss", "start_s": 20, "end_s": 40, "links": [], "params": {"probability": 0}}
        self.assertTrue(campaign.empty_fault(loss))
        self.assertFalse(campaign.empty_fault({**loss, "params": {"probability": 0.1}}))
        self.assertTrue(campaign.empty_fault({**loss, "kind": "duplicate"}))
        self.assertTrue(campaign.empty_fault({**loss, "kind": "reorder", "params": {"probability": 0, "delay_ms": 5}}))
        self.assertFalse(campaign.empty_fault({**loss, "kind": "bursty_loss"}))
        self.assertTrue(campaign.empty_fault({"kind": "thruster_lost", "start_s": 20, "end_s": 20}))
        self.assertTrue(campaign.empty_fault({"kind": "thruster_lost", "start_s": 20, "end_s": 19}))
        self.assertFalse(campaign.empty_fault({"kind": "thruster_lost", "start_s": 20, "end_s": 20.5}))
        self.assertFalse(campaign.empty_fault({"kind": "thruster_lost", "start_s": 20}))
        self.assertTrue(campaign.empty_fault({"kind": "delay", "start_s": 1, "params": {"delay_ms": 0, "jitter_ms": 0}}))
        self.assertFalse(campaign.empty_fault({"kind": "delay", "start_s": 1, "params": {"delay_ms": 5, "jitter_ms": 0}}))
        self.assertTrue(campaign.empty_fault({"kind": "delay", "start_s": 1, "end_s": 2, "params": {"delay_ms": 0}}))

    def test_a_point_leaves_out_the_faults_its_value_empties_but_keeps_their_windows(self):
        path = write_campaign("empty.yaml", """\
  - name: thruster
    duration_s: 80
    sweep: {parameter: sway thruster lost for, unit: s, values: [0, 5]}
    faults:
      - {kind: thruster_lost, vessel: 1, start_s: 20, end_s: "20 + $x", params: {axis: sway}}
      - {kind: loss, start_s: 10, end_s: 12, links: [{from: vessels, to: vessels}], params: {probability: 0.1}}
    verdict: {min_separation_m: 1.0}
  - name: loss
    duration_s: 70
    sweep: {parameter: p, values: [0, 0.3]}
    faults:
      - {kind: loss, start_s: 20, end_s: 40, links: [{from: plant, to: vessels}], params: {probability: $x}}
    verdict: {min_separation_m: 1.0}
""")
        p = {c["name"]: c for c in campaign.load_campaign(path)["cases"]}
        self.assertEqual([f["kind"] for f in p["thruster@0"]["faults"]], ["loss"])
        self.assertEqual([f["kind"] for f in p["thruster@5"]["faults"]], ["thruster_lost", "loss"])
        self.assertEqual(p["thruster@5"]["faults"][0]["end_s"], 25)
        self.assertEqual(p["loss@0"]["faults"], [])
        self.assertEqual(len(p["loss@0.3"]["faults"]), 1)
        # the baseline is judged on the window of the fault it left out
        self.assertEqual(campaign.fault_windows(p["loss@0"]), [("loss", 20.0, 40.0)])
        self.assertEqual(campaign.fault_windows(p["thruster@0"]), [("loss", 10.0, 12.0), ("thruster_lost", 20.0, 20.0)])
        self.assertEqual(campaign.fault_window_records(p["loss@0"])[0].get("left_out"), True)
        self.assertNotIn("left_out", campaign.fault_window_records(p["loss@0.3"])[0])
        # and its scenario has no fault at all
        scenario = os.path.join(WORK, "empty-loss-0.yaml")
        campaign.write_case_scenario(PAPER, p["loss@0"], None, scenario)
        with open(scenario) as f:
            self.assertTrue(f.read().rstrip().endswith("faults: []"))


class Envelope(unittest.TestCase):
    SWEEP = {"case": "s", "parameter": "loss", "unit": "", "values": [0, 0.1, 0.2, 0.3, 0.4]}
    FAIL_RULE = ("max_error_after_fault_m <=", 0.4, 0.1, False)

    def points(self, pattern):
        return [result("s", v, ok, rules=[] if ok else [self.FAIL_RULE], err=0.02 if ok else 0.4)
                for v, ok in zip(self.SWEEP["values"], pattern)]

    def test_monotone_all_and_none(self):
        e = campaign.sweep_envelope(self.SWEEP, self.points([True, True, True, False, False]))
        self.assertEqual(e["envelope"], 0.2)
        self.assertFalse(e["all_passed"])
        self.assertEqual(e["first_failure"]["value"], 0.3)
        self.assertEqual(e["first_failure"]["failed_because"], ["max_error_after_fault_m <= 0.1: 0.4"])
        self.assertEqual(e["passed_above"], [])
        e = campaign.sweep_envelope(self.SWEEP, self.points([True] * 5))
        self.assertEqual((e["envelope"], e["all_passed"], e["first_failure"]), (0.4, True, None))
        e = campaign.sweep_envelope(self.SWEEP, self.points([False, True, True, True, True]))
        self.assertEqual((e["envelope"], e["all_passed"]), (None, False))
        self.assertEqual(e["first_failure"]["value"], 0)
        self.assertEqual(campaign.envelope_value_text(e), "none (the smallest, 0, failed)")

    def test_non_monotone_pattern_stops_at_the_first_failure(self):
        results = self.points([True, True, False, True, False])
        results.reverse()  # the order of the results does not matter, the values' does
        e = campaign.sweep_envelope(self.SWEEP, results)
        self.assertEqual(e["envelope"], 0.1)
        self.assertEqual(e["first_failure"]["value"], 0.2)
        self.assertEqual(e["passed_above"], [0.3])
        self.assertEqual(e["values"], [0, 0.1, 0.2, 0.3, 0.4])
        self.assertEqual(e["pass"], [True, True, False, True, False])
        self.assertEqual([p["max_error_after_fault_m"] for p in e["points"]], [0.02, 0.02, 0.4, 0.02, 0.4])

    def test_envelope_files_and_the_before_after_plot(self):
        after_dir, before_dir = os.path.join(WORK, "env-after"), os.path.join(WORK, "env-before")
        lost = [{"vessel": 2, "t_s": 13.2, "cause": "non-finite state in trajectory.csv"}]
        delay = {"case": "d", "parameter": "delay", "unit": "ms", "values": [0, 100, 300]}
        after = self.points([True, True, True, False, True]) + \
            [result("d", 0, True), result("d", 100, True), result("d", 300, False, [self.FAIL_RULE], err=math.nan,
                                                                     sep=math.nan, lost=lost)]
        before = self.points([True, False, False, False, False]) + \
            [result("d", 0, True), result("d", 100, True), result("d", 300, True)]
        for d, results in ((after_dir, after), (before_dir, before)):
            os.makedirs(d, exist_ok=True)
            campaign.write_envelope(d, "synthetic", [self.SWEEP, delay], results)
        with open(os.path.join(after_dir, "envelope.json")) as f:
            doc = json.load(f)  # strict JSON: NaN written as null
        self.assertEqual([(s["case"], s["envelope"]) for s in doc["sweeps"]], [("s", 0.2), ("d", 100)])
        self.assertIsNone(doc["sweeps"][1]["points"][2]["max_error_after_fault_m"])
        self.assertEqual(doc["sweeps"][1]["points"][2]["lost_vessels"], lost)
        with open(os.path.join(after_dir, "envelope.md")) as f:
            md = f.read()
        self.assertIn("| s | loss | 0, 0.1, 0.2, 0.3, 0.4 | 0.2 | 0.3 (but 0.4 passed) | "
                      "max_error_after_fault_m <= 0.1: 0.4 |", md)
        self.assertIn("| d | delay (ms) | 0, 100, 300 | 100 ms | 300 |", md)
        self.assertIn("vessel 2 at 13.20 s (non-finite state in trajectory.csv)", md)
        png = os.path.join(WORK, "plots", "envelope.png")
        run = subprocess.run([sys.executable, PLOT_ENVELOPE, after_dir, "--before", before_dir, "--out", png],
                             capture_output=True, text=True, timeout=120)
        self.assertEqual(run.returncode, 0, describe(run))
        self.assertGreater(os.path.getsize(png), 5000)
        with open(os.path.join(WORK, "plots", "envelope.md")) as f:
            table = f.read()
        self.assertIn("| s | loss | 0 | 0.2 | better |", table)
        self.assertIn("| d | delay (ms) | 300 (all passed) | 100 | worse |", table)
        self.assertIn("| s | loss | 0 | 0.2 | better |", run.stdout)
        # one folder alone, as tools/flotilla faults draws it
        alone = plotter.plot_envelope(plotter.load_envelope(after_dir), os.path.join(WORK, "plots", "alone.png"))
        self.assertGreater(os.path.getsize(alone), 5000)
        missing = subprocess.run([sys.executable, PLOT_ENVELOPE, os.path.join(WORK, "no-such"), "--out", png],
                                 capture_output=True, text=True, timeout=60)
        self.assertEqual(missing.returncode, 2, describe(missing))
        self.assertIn("envelope.json", missing.stderr)

    def test_verdicts_carry_the_sweep_and_its_value(self):
        out = os.path.join(WORK, "verdicts")
        os.makedirs(out, exist_ok=True)
        results = self.points([True, False, True, True, True])
        campaign.write_verdicts(out, "synthetic", results)
        with open(os.path.join(out, "verdicts.json")) as f:
            entries = json.load(f)
        self.assertEqual([(e["case"], e["sweep"], e["sweep_value"]) for e in entries][:2],
                         [("s@0", "s", 0), ("s@0.1", "s", 0.1)])
        self.assertEqual(entries[1]["failed_because"], ["max_error_after_fault_m <= 0.1: 0.4"])
        self.assertEqual(entries[0]["failed_because"], [])
        with open(os.path.join(out, "verdicts.md")) as f:
            md = f.read()
        self.assertIn("| s@0.1 | **FAIL** |", md)
        self.assertIn("## s@0.1: FAIL\n\n- sweep s at x = 0.1\n- failed because: max_error_after_fault_m <= 0.1: 0.4", md)


class Figures(unittest.TestCase):
    """The new figures on synthetic run folders."""

    CASE = {"name": "synthetic", "duration_s": 30, "faults": [
        {"kind": "loss", "start_s": 10, "end_s": 15, "links": [], "params": {"probability": 0.2}}],
        "verdict": {"min_separation_m": 1.0, "max_error_after_fault_m": 0.1, "recovery_within_s": 10,
                    "max_transitions_per_vessel_per_s": 0.9}}
    # vessel 1 changes mode 5 times in [10, 15] (both ends count) and 3 times outside; vessel 3 once
    MODES = [(5.0, 1, "waiting", "nominal", 0), (9.9, 1, "nominal", "degraded", 4), (10.0, 1, "degraded", "nominal", 0),
             (11.0, 1, "nominal", "degraded", 4), (12.0, 1, "degraded", "nominal", 0), (12.5, 3, "nominal", "degraded", 4),
             (13.0, 1, "nominal", "degraded", 4), (15.0, 1, "degraded", "nominal", 0), (15.1, 1, "nominal", "degraded", 4)]

    def test_transitions_rate_is_the_worst_vessels_in_the_faults_span(self):
        run = os.path.join(WORK, "run-clean")
        write_run(run, modes=self.MODES)
        fig = campaign.case_figures(self.CASE, run, [1, 2, 3, 4])
        self.assertAlmostEqual(fig["transitions_per_vessel_per_s"], 5 / 5.0)
        rules = {n: (val, ok) for n, val, _, ok in campaign.judge(self.CASE, fig)}
        rate_rule = [n for n in rules if n.startswith("mode transitions per vessel per s")]
        self.assertEqual(len(rate_rule), 1, rules)
        self.assertFalse(rules[rate_rule[0]][1])  # 1.0 > 0.9
        relaxed = {**self.CASE, "verdict": {**self.CASE["verdict"], "max_transitions_per_vessel_per_s": 1.0}}
        self.assertTrue(all(ok for _, _, _, ok in campaign.judge(relaxed, fig)), campaign.judge(relaxed, fig))
        # no fault: the whole run is the window (8 transitions of vessel 1 in 30 s)
        self.assertAlmostEqual(campaign.case_figures({**self.CASE, "faults": []}, run, [1, 2, 3, 4])
                               ["transitions_per_vessel_per_s"], 8 / 30.0)
        # a window of no length has no rate (None), and the rule on it fails
        self.assertIsNone(campaign.transitions_rate([], [1, 2], 20.0, 20.0))
        self.assertIsNone(campaign.transitions_rate([{"t_s": 20.0, "vessel": 2}], [1, 2], 20.0, 20.0))
        rows = campaign.judge(self.CASE, {**fig, "transitions_per_vessel_per_s": None})
        self.assertFalse([ok for n, _, _, ok in rows if n.startswith("mode transitions per vessel per s")][0])
        # the return to waiting as the mission stops is the mission's end, not a link's
        stop = {"t_s": 15.0, "vessel": 3, "from": "degraded", "to": "waiting", "reason": 1}
        lost = {"t_s": 15.0, "vessel": 3, "from": "nominal", "to": "degraded", "reason": 4}
        self.assertEqual(campaign.transitions_rate([stop], [1, 3], 10.0, 15.0), 0.0)
        self.assertAlmostEqual(campaign.transitions_rate([stop, lost], [1, 3], 10.0, 15.0), 1 / 5.0)

    def test_detection_latency_is_measured_from_the_recorded_start_never_clamped(self):
        # GIVEN a dropout scheduled at 10 s that the plant recorded starting at 10.02 s, and vessel 1
        # entering failsafe at 10.08 s on its own clock
        case = {"name": "dropout", "duration_s": 30, "faults": [{"kind": "sensor_dropout", "vessel": 1,
                                                                 "start_s": 10.0, "end_s": 11.0}],
                "verdict": {"detect_mode": "failsafe", "detect_within_s": 0.5, "watchers": [1]}}
        run = os.path.join(WORK, "run-detect")
        modes = [(0.01, 1, "waiting", "nominal", 0), (10.08, 1, "nominal", "failsafe", 2),
                 (11.3, 1, "failsafe", "nominal", 0)]
        write_run(run, modes=modes)
        os.makedirs(os.path.join(run, "faults"), exist_ok=True)
        with open(os.path.join(run, "faults", "plant.jsonl"), "w") as f:
            f.write(json.dumps({"process": "plant", "kind": "sensor_dropout", "start_s": 10.0, "vessel": 1,
                                "event": "start", "mission_time_s": 10.02, "t_monotonic_s": 5.0}) + "\n")
        # THEN the latency is the mode change minus the recorded start, to the bit
        fig = campaign.case_figures(case, run, [1, 2, 3, 4])
        self.assertEqual(fig["fault_start_s"], 10.02)
        self.assertEqual(fig["fault_start_by"], "plant")
        self.assertEqual(fig["detection_latency_s"], 10.08 - 10.02)
        self.assertEqual(fig["false_detections"], [])
        self.assertTrue(all(ok for _, _, _, ok in campaign.judge(case, fig)), campaign.judge(case, fig))
        # WHEN the vessel was in failsafe already before the start: a false detection, latency negative
        write_run(run, modes=[(0.01, 1, "waiting", "nominal", 0), (9.9, 1, "nominal", "failsafe", 2),
                              (11.3, 1, "failsafe", "nominal", 0)])
        fig = campaign.case_figures(case, run, [1, 2, 3, 4])
        self.assertAlmostEqual(fig["detection_latency_s"], 9.9 - 10.02)
        self.assertEqual(fig["false_detections"], [{"vessel": 1, "t_s": 9.9}])
        failed = [n for n, _, _, ok in campaign.judge(case, fig) if not ok]
        self.assertEqual(len(failed), 2, failed)  # the latency rule and the false-detection rule
        self.assertTrue(any(n.startswith("false detections") for n in failed), failed)
        # WHEN no process recorded the fault: no latency, and the rule fails naming the fault
        os.remove(os.path.join(run, "faults", "plant.jsonl"))
        fig = campaign.case_figures(case, run, [1, 2, 3, 4])
        self.assertIsNone(fig["detection_latency_s"])
        bad = [n for n, _, _, ok in campaign.judge(case, fig) if not ok]
        self.assertTrue(any("no record of the start of sensor_dropout at 10.0 s" in n for n in bad), bad)

    def test_a_launcher_kill_is_put_on_the_gateways_mission_clock(self):
        # GIVEN the launcher's SIGKILL at CLOCK_MONOTONIC 140.0 s and gateway status records: old
        # ones (start 99.0 s, then 99.99 s: the plant stalled since), the last before the kill
        # (start 100.0 s), one after the kill
        case = {"name": "kill", "duration_s": 60, "faults": [{"kind": "kill_vessel", "vessel": 3, "start_s": 40.0,
                                                              "end_s": 50.0}],
                "verdict": {"detect_within_s": 0.5, "watchers": [1]}}
        run = os.path.join(WORK, "run-kill")
        write_run(run, modes=[(0.01, 1, "waiting", "nominal", 0), (40.11, 1, "nominal", "degraded", 4)], duration=60)
        os.makedirs(os.path.join(run, "faults"), exist_ok=True)
        with open(os.path.join(run, "faults", "launcher.jsonl"), "w") as f:
            f.write(json.dumps({"process": "launcher", "kind": "kill_vessel", "start_s": 40.0, "vessel": 3,
                                "event": "start", "action": "kill", "mission_time_s": 40.03,
                                "t_monotonic_s": 140.0}) + "\n")
        with open(os.path.join(run, "gateway_status.jsonl"), "w") as f:
            for t_mono, mission in ((101.0, 2.0), (138.0, 38.01), (139.0, 39.0), (141.0, 20.0)):
                f.write(json.dumps({"t_monotonic_s": t_mono, "state": "running", "mission_time_s": mission}) + "\n")
        # THEN the fault started at 140.0 - 100.0 = 40.0 s of mission time, not the launcher's estimate
        # nor the start before the stall
        fig = campaign.case_figures(case, run, [1, 2, 3, 4])
        self.assertAlmostEqual(fig["fault_start_s"], 40.0, places=9)
        self.assertAlmostEqual(fig["detection_latency_s"], 0.11, places=9)

    def test_a_clean_run_loses_no_vessel(self):
        run = os.path.join(WORK, "run-clean-2")
        write_run(run, modes=self.MODES[:1])
        fig = campaign.case_figures(self.CASE, run, [1, 2, 3, 4])
        self.assertEqual(fig["lost_vessels"], [])
        self.assertEqual(fig["min_separation_m"], 6.0)
        self.assertAlmostEqual(fig["max_error_after_fault_m"], 0.02)
        self.assertEqual(fig["recovery_time_s"], 0.0)
        rules = campaign.judge(self.CASE, fig)
        self.assertEqual(rules[0][0], "vessels lost ==")
        self.assertTrue(rules[0][3])
        self.assertTrue(all(r[3] for r in rules), rules)

    def test_nan_and_inf_rows_make_lost_vessels_and_failing_figures(self):
        run = os.path.join(WORK, "run-nan")
        write_run(run, nan_vessel=2, nan_from=13.2, inf_vessel=4, inf_at=20.0, modes=self.MODES[:1])
        errors = campaign.read_errors(run)
        self.assertTrue(math.isfinite(errors[13.0][0]) and math.isfinite(errors[13.0][1]))
        self.assertTrue(math.isnan(errors[13.2][0]) and math.isnan(errors[13.2][1]))
        fig = campaign.case_figures(self.CASE, run, [1, 2, 3, 4])
        self.assertEqual(fig["lost_vessels"], [{"vessel": 2, "t_s": 13.2, "cause": "non-finite state in trajectory.csv"},
                                               {"vessel": 4, "t_s": 20.0, "cause": "non-finite state in trajectory.csv"}])
        self.assertTrue(math.isnan(fig["min_separation_m"]))  # metrics.json null: from the trajectory
        self.assertTrue(math.isnan(fig["max_error_after_fault_m"]))
        self.assertTrue(math.isnan(fig["max_error_after_convergence_m"]))
        self.assertEqual(fig["recovery_time_s"], math.inf)  # NaN to the end: never back under the bound
        rules = {n: ok for n, _, _, ok in campaign.judge(self.CASE, fig)}
        self.assertFalse(rules["vessels lost =="])
        self.assertFalse(rules["min_separation_m >="])
        self.assertFalse(rules["recovery_time_s <="])
        # verdicts.md says why, with the vessels and times
        out = os.path.join(WORK, "nan-verdicts")
        os.makedirs(out, exist_ok=True)
        r = {"case": "synthetic", "pass": False, "run_exit_code": 0, "run_completed": True,
             "rules": campaign.judge(self.CASE, fig), "figures": fig}
        entries = campaign.write_verdicts(out, "synthetic", [r])
        self.assertIsNone(entries[0]["min_separation_m"])
        with open(os.path.join(out, "verdicts.json")) as f:
            json.load(f)  # strict JSON after all (NaN as null)
        with open(os.path.join(out, "verdicts.md")) as f:
            md = f.read()
        lost_text = ("vessel 2 at 13.20 s (non-finite state in trajectory.csv); "
                     "vessel 4 at 20.00 s (non-finite state in trajectory.csv)")
        self.assertIn(f"- vessels lost == 0: {lost_text} (FAIL)", md)
        self.assertIn(f"- failed because: vessels lost == 0: {lost_text}; min_separation_m >= 1: NaN (not finite)", md)

    def test_one_nan_sample_among_finite_ones_is_not_taken_as_small(self):
        run = os.path.join(WORK, "run-glitch")
        write_run(run, nan_vessel=3, nan_from=20.0, nan_until=20.0, modes=self.MODES[:1])
        errors = campaign.read_errors(run)
        self.assertTrue(math.isfinite(errors[19.8][0]) and math.isfinite(errors[20.2][0]))
        fig = campaign.case_figures(self.CASE, run, [1, 2, 3, 4])
        self.assertTrue(math.isnan(fig["max_error_after_fault_m"]), fig["max_error_after_fault_m"])
        self.assertAlmostEqual(fig["recovery_time_s"], 20.0 - 15.0)  # the NaN sample is above the bound
        self.assertEqual(fig["lost_vessels"], [{"vessel": 3, "t_s": 20.0, "cause": campaign.TRAJECTORY_LOST_CAUSE}])

    def test_a_record_that_stops_before_the_faults_end_has_no_recovery(self):
        run = os.path.join(WORK, "run-short")
        write_run(run, duration=12.0, modes=self.MODES[:1])  # the case's fault ends at 15 s
        fig = campaign.case_figures(self.CASE, run, [1, 2, 3, 4])
        self.assertIsNone(fig["recovery_time_s"])
        self.assertIsNone(fig["max_error_after_fault_m"])
        rules = {n: ok for n, _, _, ok in campaign.judge(self.CASE, fig)}
        self.assertFalse(rules["recovery_time_s <="])

    def test_metrics_lost_vessels_take_precedence_over_the_trajectory(self):
        run = os.path.join(WORK, "run-recorded")
        recorded = [{"vessel": 3, "t_s": 7.25, "cause": "state left physical bounds"}]
        write_run(run, nan_vessel=2, nan_from=13.2, metrics_extra={"lost_vessels": recorded}, modes=self.MODES[:1])
        fig = campaign.case_figures(self.CASE, run, [1, 2, 3, 4])
        self.assertEqual(fig["lost_vessels"], recorded)
        self.assertEqual(campaign.format_lost(fig["lost_vessels"]), "vessel 3 at 7.25 s (state left physical bounds)")
        run = os.path.join(WORK, "run-recorded-none")
        write_run(run, metrics_extra={"lost_vessels": []}, modes=self.MODES[:1])
        self.assertEqual(campaign.case_figures(self.CASE, run, [1, 2, 3, 4])["lost_vessels"], [])


class CampaignWithStubbedRuns(unittest.TestCase):
    """tools/flotilla faults end to end with its `flotilla run` replaced by a stub that writes a
    synthetic run folder: the verdicts, the envelope files and figure, the timelines."""

    def test_a_sweep_campaign_gives_verdicts_and_its_envelope(self):
        loader = importlib.machinery.SourceFileLoader("flotilla_cli_under_test", FLOTILLA)
        spec = importlib.util.spec_from_loader(loader.name, loader)
        cli = importlib.util.module_from_spec(spec)
        loader.exec_module(cli)
        path = write_campaign("stubbed.yaml", """\
  - name: loss
    duration_s: 30
    sweep: {parameter: loss probability, values: [0, 0.1, 0.3, 0.5]}
    faults:
      - {kind: loss, start_s: 10, end_s: 15, links: [{from: vessels, to: vessels}], params: {probability: $x}}
    verdict: {min_separation_m: 1.0, max_error_after_fault_m: 0.1, recovery_within_s: 10}
  - name: plain
    duration_s: 30
    faults: [{kind: partition, start_s: 10, end_s: 12, isolate: vessel_2}]
    verdict: {min_separation_m: 1.0}
""")
        runs = []

        def stub(argv):  # x = 0.3 loses vessel 2 at 13.2 s; the others are clean
            out = argv[argv.index("--out") + 1]
            runs.append(os.path.relpath(out, WORK))
            write_run(out, **({"nan_vessel": 2, "nan_from": 13.2} if out.endswith("x=0.3") else {}))
            return 0, None

        cli.run_child = stub
        out = os.path.join(WORK, "stubbed-out")
        stdout = io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
            rc = cli.main(["faults", path, "--out", out])
        self.assertEqual(rc, 1, stdout.getvalue())
        self.assertEqual(runs, [os.path.join("stubbed-out", "loss", f"x={v}") for v in ("0", "0.1", "0.3", "0.5")] +
                         [os.path.join("stubbed-out", "plain")])
        with open(os.path.join(out, "verdicts.json")) as f:
            verdicts = {v["case"]: v for v in json.load(f)}
        self.assertEqual([(c, v.get("sweep"), v.get("sweep_value"), v["pass"]) for c, v in verdicts.items()],
                         [("loss@0", "loss", 0, True), ("loss@0.1", "loss", 0.1, True), ("loss@0.3", "loss", 0.3, False),
                          ("loss@0.5", "loss", 0.5, True), ("plain", None, None, True)])
        self.assertEqual(verdicts["loss@0.3"]["lost_vessels"],
                         [{"vessel": 2, "t_s": 13.2, "cause": campaign.TRAJECTORY_LOST_CAUSE}])
        # the baseline point is judged on the window of the loss it left out
        self.assertEqual(verdicts["loss@0"]["fault_windows"],
                         [{"kind": "loss", "start_s": 10.0, "end_s": 15.0, "left_out": True}])
        with open(os.path.join(out, "envelope.json")) as f:
            envelope = json.load(f)["sweeps"]
        self.assertEqual([(e["case"], e["envelope"], e["first_failure"]["value"], e["passed_above"]) for e in envelope],
                         [("loss", 0.1, 0.3, [0.5])])
        with open(os.path.join(out, "envelope.md")) as f:
            self.assertIn("| loss | loss probability | 0, 0.1, 0.3, 0.5 | 0.1 | 0.3 (but 0.5 passed) | vessels lost == 0: "
                          "vessel 2 at 13.20 s (non-finite state in trajectory.csv); ", f.read())
        self.assertIn("| loss@0.3 | **FAIL** |", stdout.getvalue())
        self.assertGreater(os.path.getsize(os.path.join(out, "envelope.png")), 5000)
        for d in ("loss/x=0.3", "loss/x=0", "plain"):
            self.assertGreater(os.path.getsize(os.path.join(out, d, "timeline.png")), 5000, d)


class CommandLine(unittest.TestCase):
    def faults(self, *args):
        return subprocess.run([FLOTILLA, "faults", *args], capture_output=True, text=True, timeout=120,
                              stdin=subprocess.DEVNULL)

    def test_a_bad_sweep_exits_2_naming_the_key_and_starts_nothing(self):
        verdict = "verdict: {min_separation_m: 1}"
        fault = "{kind: loss, start_s: 1, links: [{from: vessels, to: vessels}], params: {probability: $x}}"
        for name, case, needle in (
                ("decreasing", f"{{name: a, duration_s: 20, sweep: {{parameter: p, values: [0.2, 0.1]}}, "
                               f"faults: [{fault}], {verdict}}}",
                 "cases[0].sweep.values: [0.2, 0.1] is not increasing"),
                ("no-parameter", f"{{name: a, duration_s: 20, sweep: {{values: [0.1]}}, faults: [{fault}], {verdict}}}",
                 "cases[0].sweep.parameter: missing required key (sweep case a)"),
                ("no-values", f"{{name: a, duration_s: 20, sweep: {{parameter: p, values: []}}, faults: [], {verdict}}}",
                 "cases[0].sweep.values: []; allowed: a non-empty list of finite numbers"),
                ("bad-key", f"{{name: a, duration_s: 20, sweep: {{parameter: p, values: [1], step: 1}}, faults: [], "
                            f"{verdict}}}", "cases[0].sweep.step: unknown key"),
                ("outside", f"{{name: a, duration_s: 20, faults: [{fault}], {verdict}}}",
                 "cases[0].faults[0].params.probability: $x outside a sweep"),
                ("count", f"{{name: a, duration_s: 20, sweep: {{parameter: p, values: [2, 5]}}, faults: [{{kind: "
                          f"kill_vessel, vessels: [1, 2, 3, 4], count: $x, start_s: 5, end_s: 6}}], {verdict}}}",
                 "cases[0].faults[0].count: 5; allowed: a whole number in [0, 4] (the vessels listed) "
                 "(sweep case a, x = 5)")):
            path = write_campaign(f"bad-{name}.yaml", f"  - {case}\n")
            out = os.path.join(WORK, f"bad-{name}-out")
            for extra in ([], ["--check"]):
                result = self.faults(path, "--out", out, *extra)
                self.assertEqual(result.returncode, 2, describe(result))
                self.assertIn(f"{path}: {needle}", result.stderr)
                self.assertFalse(os.path.exists(out), name)

    def test_check_on_the_envelope_campaign_lists_every_point(self):
        out = os.path.join(WORK, "envelope-check")
        result = self.faults(ENVELOPE_CAMPAIGN, "--out", out, "--check")
        self.assertEqual(result.returncode, 0, describe(result))
        listed = {line.split(":")[0]: line for line in result.stdout.splitlines() if ", faults: " in line}
        expected = [f"plant_link_loss@{v}" for v in ("0.1", "0.2", "0.3", "0.4", "0.5")] + \
            [f"thruster_axis_lost@{v}" for v in ("2", "5", "10", "20")] + \
            [f"vessels_restarting@{v}" for v in ("1", "2", "4")] + \
            [f"vessel_link_delay@{v}" for v in ("50", "100", "300", "500")]
        self.assertEqual(list(listed), expected, result.stdout)
        self.assertIn("16 cases valid (16 of them points of 4 sweeps); nothing run", result.stdout)
        self.assertTrue(listed["plant_link_loss@0.3"].endswith("faults: loss"), listed)
        self.assertTrue(listed["thruster_axis_lost@5"].endswith("faults: thruster_lost"), listed)
        self.assertTrue(listed["vessel_link_delay@300"].endswith("faults: delay"), listed)
        self.assertIn(" 80 s, realtime, loopback", listed["thruster_axis_lost@5"])
        self.assertIn(" 70 s, realtime, loopback", listed["plant_link_loss@0.3"])
        with open(os.path.join(out, "vessels_restarting", "x=2", "scenario.yaml")) as f:
            appended = f.read().split("# appended by tools/flotilla faults")[1]
        self.assertEqual(re.findall(r"vessel: (\d+)", appended), ["1", "2"])
        with open(os.path.join(out, "thruster_axis_lost", "x=10", "scenario.yaml")) as f:
            self.assertIn("end_s: 30", f.read())
        with open(os.path.join(out, "plant_link_loss", "x=0.4", "scenario.yaml")) as f:
            self.assertIn("probability: 0.4", f.read())
        self.assertFalse(os.path.exists(os.path.join(out, "verdicts.json")))
        self.assertFalse(os.path.exists(os.path.join(out, "envelope.json")))

    def test_cases_selects_a_whole_sweep_or_one_point(self):
        out = os.path.join(WORK, "envelope-check-some")
        result = self.faults(ENVELOPE_CAMPAIGN, "--out", out, "--check", "--cases", "vessel_link_delay,thruster_axis_lost@5")
        self.assertEqual(result.returncode, 0, describe(result))
        listed = [line.split(":")[0] for line in result.stdout.splitlines() if ", faults: " in line]
        self.assertEqual(listed, ["thruster_axis_lost@5"] + [f"vessel_link_delay@{v}" for v in
                                                             ("50", "100", "300", "500")])
        result = self.faults(ENVELOPE_CAMPAIGN, "--out", out, "--check", "--cases", "no_such_sweep")
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("--cases: no case no_such_sweep", result.stderr)

    def test_a_point_the_loader_refuses_is_named_and_nothing_starts(self):
        path = write_campaign("refused-point.yaml", """\
  - name: dropout
    duration_s: 20
    sweep: {parameter: dropout length, unit: s, values: [1, 30]}
    faults:
      - {kind: sensor_dropout, vessel: 1, start_s: 5, end_s: "5 + $x"}
    verdict: {min_separation_m: 1}
""")
        out = os.path.join(WORK, "refused-point-out")
        result = self.faults(path, "--out", out, "--check")
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn(os.path.join(out, "dropout", "x=30", "scenario.yaml") + ": faults[0].end_s: 35 is out of range",
                      result.stderr)
        self.assertFalse(any(os.path.exists(os.path.join(out, "dropout", d, "processes.json")) for d in ("x=1", "x=30")))


if __name__ == "__main__":
    support.main(WORK)
