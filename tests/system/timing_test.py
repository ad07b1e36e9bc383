#!/usr/bin/python3
"""Tests of `tools/flotilla timing`: the HIL-style timing report of a real fleet run.

They assert what the report must be, never how fast this shared machine is: every control
thread reads 0 heap allocations and 0 page faults after warm-up over a real 10 s run with DDS,
counts add up, percentiles are ordered, latencies are positive, the baselines ran in the same
run, the verdicts agree with the numbers, the plots exist, and nothing is left running. Also the
report builder on known inputs. DDS domains 120..125.
"""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import FLOTILLA, PAPER, SOURCE_DIR, describe  # noqa: E402

sys.path.insert(0, os.path.join(SOURCE_DIR, "tools", "timing"))
import timing_report  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-timing-test-")
PERCENTILE_ORDER = ("p50", "p90", "p99", "p999", "max")
RUN_TIMEOUT_S = 300


def flotilla(*args):
    return subprocess.run([FLOTILLA, *args], capture_output=True, text=True, timeout=RUN_TIMEOUT_S,
                          stdin=subprocess.DEVNULL)


def flotilla_timed(*args):
    """flotilla(*args), and CLOCK_MONOTONIC (ns, the clock of every event and stall of a timing
    run) just before and just after it."""
    started_ns = time.monotonic_ns()
    result = flotilla(*args)
    return result, started_ns, time.monotonic_ns()


def leftover_processes():
    """Processes of a timing run still alive (baselines, hogs, fleet)."""
    names = ("cyclictest", "flotilla-dds-pin", "flotilla-vessel", "flotilla-plant", "flotilla-gatewa")
    out = subprocess.run(["ps", "-eo", "pid,comm,args"], capture_output=True, text=True).stdout
    # by program name (comm), not by arguments: a build of flotilla-gateway is not a leftover
    return [line for line in out.splitlines()[1:]
            if any(line.split(None, 2)[1:2] == [n[:15]] for n in names) or "while True: pass" in line]


class ReportBuilderOnKnownInputs(unittest.TestCase):
    def test_percentiles_of_buckets_use_the_upper_edge_capped_at_the_max(self):
        buckets = [(k, k + 1, 1) for k in range(1, 101)]  # 1..100 us, one each
        self.assertEqual(timing_report.percentile_of_buckets(buckets, 0.5, 100.0), 51.0)
        self.assertEqual(timing_report.percentile_of_buckets(buckets, 0.99, 100.0), 100.0)
        self.assertEqual(timing_report.percentile_of_buckets([], 0.5, 0.0), 0.0)

    def test_cyclictest_json_is_read_into_a_summary(self):
        path = os.path.join(WORK, "cyclictest.json")
        with open(path, "w") as f:
            json.dump({"thread": {"0": {"histogram": {"50": 90, "60": 9, "400": 1}, "cycles": 100,
                                        "min": 50, "max": 400, "avg": 58.4}}}, f)
        s = timing_report.cyclictest_summary(path)
        self.assertEqual(s["count"], 100)
        self.assertEqual((s["p50"], s["p90"], s["p99"], s["max"]), (51.0, 51.0, 61.0, 400.0))
        self.assertEqual(s["mean"], 58.4)

    def test_a_malformed_file_is_a_clear_error(self):
        path = os.path.join(WORK, "broken.json")
        with open(path, "w") as f:
            f.write("{not json")
        with self.assertRaises(timing_report.TimingInputError) as e:
            timing_report.cyclictest_summary(path)
        self.assertIn("broken.json", str(e.exception))

    def test_verdicts_follow_the_budget(self):
        report = {"clock": "realtime", "control_period_us": 10000.0,
                  "cyclictest": {"wakeup_latency_us": {"p99": 100.0}},
                  "dds_round_trip_us": {"p50": 200.0},
                  "vessels": [{"id": 1, "control_thread_allocations": 0, "control_thread_page_faults": 2,
                               "overruns": 0, "wakeup_latency_us": {"p99": 140.0},
                               "compute_us": {"p50": 10.0},
                               "sensor_to_actuator_us": {"p50": 500.0, "p99": 9000.0}}]}
        budget = {"wakeup_p99_vs_cyclictest": 1.5, "sensor_to_actuator_p99_periods": 1.0,
                  "sensor_to_actuator_p50_vs_dds": 2.0, "max_overruns": 0, "max_allocations": 0,
                  "max_page_faults": 0}
        rows = {r[0]: r for r in timing_report.verdicts(report, budget)}
        self.assertTrue(rows["control_thread_allocations"][4])
        self.assertFalse(rows["control_thread_page_faults"][4])        # 2 > 0
        self.assertTrue(rows["wakeup_latency_p99_us"][4])               # 140 <= 150
        self.assertEqual(rows["wakeup_latency_p99_us"][3], 150.0)
        self.assertTrue(rows["sensor_to_actuator_p99_us"][4])           # 9000 <= 10000
        self.assertFalse(rows["sensor_to_actuator_p50_us"][4])          # 500 > 2 x (200 + 10)
        self.assertEqual(rows["sensor_to_actuator_p50_us"][3], 420.0)


class TimingRun(unittest.TestCase):
    def check_histogram(self, h, name, positive=True):
        values = [h[k] for k in PERCENTILE_ORDER]
        self.assertEqual(values, sorted(values), f"{name}: percentiles out of order: {h}")
        if positive:
            self.assertGreater(h["count"], 0, name)
            self.assertGreater(h["p50"], 0.0, f"{name}: {h}")
        self.assertLessEqual(h["mean"], h["max"] + 1e-9, name)

    def test_a_realtime_report_of_ten_seconds_with_baselines(self):
        out = os.path.join(WORK, "realtime")
        result, started_ns, ended_ns = flotilla_timed("timing", PAPER, "--out", out, "--duration", "10",
                                                      "--domain", "120")
        # Verdicts on timing may fail on a loaded machine (exit 1); the report must still be whole.
        self.assertIn(result.returncode, (0, 1), describe(result))
        with open(os.path.join(out, "timing.json")) as f:
            report = json.load(f)
        self.assertEqual(report["clock"], "realtime")
        self.assertEqual(report["run_exit_code"], 0, describe(result))
        self.assertEqual(sorted(v["id"] for v in report["vessels"]), [1, 2, 3, 4])
        rate = report["control_rate_hz"]
        for v in report["vessels"]:
            name = f"vessel {v['id']}"
            # the embedded claims, on the running process with DDS running
            self.assertEqual(v["control_thread_allocations"], 0, name)
            self.assertEqual(v["control_thread_page_faults"], 0, name)
            self.assertTrue(v["granted"]["memory_locked"] or v["granted"]["warnings"], name)
            # counts add up
            self.assertEqual(v["measured_cycles"], v["cycles"] - v["warmup_cycles"], name)
            self.assertEqual(v["wakeup_latency_us"]["count"], v["measured_cycles"], name)
            self.assertEqual(v["compute_us"]["count"], v["measured_cycles"], name)
            self.assertGreaterEqual(v["cycles"], 0.8 * 10 * rate, name)
            self.assertEqual(v["answered"] + v["unanswered"], v["samples_sent"], name)
            self.assertLessEqual(v["answered_late"], v["answered"], name)
            self.assertEqual(v["sensor_to_actuator_us"]["count"], v["answered"], name)
            self.assertEqual(len(v["compute_windows_us"]), v["measured_cycles"] // int(rate), name)
            # latencies positive and ordered
            for key in ("wakeup_latency_us", "compute_us", "sensor_to_actuator_us", "sensor_delivery_us",
                        "period_us"):
                self.check_histogram(v[key], f"{name} {key}")
            self.assertLess(v["sensor_delivery_us"]["p50"], v["sensor_to_actuator_us"]["p50"], name)
            self.assertGreater(v["period_us"]["p50"], 0.5e6 / rate, name)
            self.assertLess(v["period_us"]["p50"], 1.5e6 / rate, name)
            self.assertGreater(v["rss_kib"], 0, name)
        cyc = report["cyclictest"]
        self.assertGreaterEqual(cyc["cycles"], 0.8 * 10 * rate)
        self.check_histogram(cyc["wakeup_latency_us"], "cyclictest")
        # the scenario's priority: on cyclictest's command line, and what the kernel ran it at (/proc)
        self.assertEqual(cyc["priority_requested"], report["fifo_priority"])
        self.assertEqual(cyc["priority"], report["fifo_priority"])
        self.check_histogram(report["dds_round_trip_us"], "dds round trip")
        # answered (round trips) and unanswered (flags left clear) are counted apart, per ping
        ping = report["dds_pingpong"]
        self.assertGreater(ping["answered"], 0.9 * ping["sent"], ping)
        self.assertEqual(ping["unexpected"], 0, ping)
        self.assertEqual(ping["answered"], report["dds_round_trip_us"]["count"], ping)
        self.assertEqual(ping["answered"] + ping["unanswered"], ping["sent"], ping)
        # the verdicts agree with the numbers and the exit code
        for r in report["verdicts"]:
            self.assertEqual(r["pass"], r["value"] <= r["limit"], r)
        self.assertEqual(report["pass"], all(r["pass"] for r in report["verdicts"]))
        self.assertEqual(result.returncode, 0 if report["pass"] else 1)
        self.assertIn("wakeup_p99_vs_cyclictest_p99", report["ratios"])
        for png in ("timing_wakeup_histograms.png", "timing_sensor_to_actuator.png", "timing_compute_over_run.png"):
            self.assertGreater(os.path.getsize(os.path.join(out, png)), 1000, png)
        self.assertIn("check", result.stdout)
        self.assertIn("cyclictest wake-up (baseline)", result.stdout)
        self.check_attribution(out, report, result, started_ns, ended_ns)
        self.assertEqual(leftover_processes(), [])

    def check_attribution(self, out, report, result, started_ns, ended_ns):
        """Overruns and late wake-ups time-stamped in this run and matched with the baselines'
        stalls: the raw counts kept, the unexplained ones no more than those, every explained one
        in reach of its stall, the verdict on the unexplained ones. No machine-dependent number."""
        a = report["attribution"]
        margin_s = a["margin_us"] * 1e-6
        self.assertEqual(a["margin_us"], report["control_period_us"])
        self.assertEqual(a["cyclictest_spike_threshold_us"], report["control_period_us"] // 10)
        self.assertGreater(a["dds_slow_threshold_us"], 0)
        stalls = {(s["start"], s["end"]) for s in a["stalls"]}
        for s in a["stalls"]:
            self.assertLessEqual(s["start"], s["end"], s)
            self.assertTrue(started_ns / 1e9 <= s["start"] and s["end"] <= ended_ns / 1e9, (s, started_ns, ended_ns))
        self.assertGreaterEqual(sum(a["stall_sources"].values()), len(a["stalls"]), a["stall_sources"])
        verdicts = {r["vessel"]: r for r in report["verdicts"] if r["check"] == "unexplained_overruns"}
        for v in report["vessels"]:
            name = f"vessel {v['id']}"
            with open(os.path.join(out, "timing", f"vessel-{v['id']}.json")) as f:
                raw = json.load(f)
            threshold_ns = raw["late_wakeup_threshold_us"] * 1e3
            self.assertEqual(threshold_ns, 1e9 / report["control_rate_hz"] / 10, name)
            for e in raw["events"]:
                self.assertTrue(started_ns <= e["t_ns"] <= ended_ns, (name, e))
                if e["kind"] == "late_wakeup":
                    self.assertGreater(e["late_ns"], threshold_ns, (name, e))
                else:
                    self.assertGreaterEqual(e["missed"], 1, (name, e))
            # every overrun is logged or counted as dropped; explained + unexplained = raw
            logged = sum(e["missed"] for e in raw["events"] if e["kind"] == "overrun")
            self.assertEqual(logged + raw["events_dropped_overruns"], raw["overruns"], name)
            self.assertEqual(v["overruns"], raw["overruns"], name)
            self.assertLessEqual(0, v["unexplained_overruns"])
            self.assertLessEqual(v["unexplained_overruns"], v["overruns"], name)
            self.assertEqual(v["unexplained_overruns"] + sum(e["missed"] for e in v["explained_overruns"]),
                             v["overruns"], name)
            self.assertLessEqual(v["unexplained_late_wakeups"], v["late_wakeups"], name)
            self.assertEqual(v["unexplained_late_wakeups"] + len(v["explained_late_wakeups"]), v["late_wakeups"], name)
            self.assertGreaterEqual(v["late_wakeup_limit_us"], raw["late_wakeup_threshold_us"], name)
            for e in v["explained_overruns"] + v["explained_late_wakeups"]:
                stall = e["stall"]
                self.assertIn((stall["start"], stall["end"]), stalls, (name, e))
                # the event's span [t - magnitude, t] reaches the stall widened by the margin
                self.assertLessEqual(stall["start"] - margin_s, e["t"] + 1e-9, (name, e))
                self.assertLessEqual(e["t"] - e["magnitude"] * 1e-6, stall["end"] + margin_s + 1e-9, (name, e))
            self.assertEqual(verdicts[v["id"]]["value"], v["unexplained_overruns"], name)
        self.assertIn("unexplained", result.stdout)

    def test_a_lockstep_report_has_compute_time_only_and_says_so(self):
        out = os.path.join(WORK, "lockstep")
        result = flotilla("timing", PAPER, "--out", out, "--duration", "5", "--clock", "lockstep",
                          "--domain", "122")
        self.assertEqual(result.returncode, 0, describe(result))
        with open(os.path.join(out, "timing.json")) as f:
            report = json.load(f)
        self.assertIn("lockstep", report["note"])
        self.assertNotIn("cyclictest", report)
        for v in report["vessels"]:
            self.assertNotIn("wakeup_latency_us", v)
            self.assertNotIn("sensor_to_actuator_us", v)
            self.check_histogram(v["compute_us"], f"vessel {v['id']} compute")
            self.assertEqual(v["control_thread_allocations"], 0)
        self.assertEqual({r["check"] for r in report["verdicts"]},
                         {"control_thread_allocations", "control_thread_page_faults"})
        self.assertFalse(os.path.exists(os.path.join(out, "timing_wakeup_histograms.png")))
        self.assertTrue(os.path.exists(os.path.join(out, "timing_compute_over_run.png")))

    def test_cpu_load_runs_and_its_hogs_are_gone_afterwards(self):
        out = os.path.join(WORK, "cpu")
        result = flotilla("timing", PAPER, "--out", out, "--duration", "4", "--load", "cpu",
                          "--domain", "124", "--no-plots")
        self.assertIn(result.returncode, (0, 1), describe(result))
        with open(os.path.join(out, "timing.json")) as f:
            report = json.load(f)
        self.assertEqual(report["load"], "cpu")
        self.assertEqual(len(report["vessels"]), 4)
        self.assertEqual(leftover_processes(), [])

    def test_bad_usage_exits_2_and_starts_nothing(self):
        result = flotilla("timing", PAPER, "--out", os.path.join(WORK, "bad"), "--load", "gpu")
        self.assertEqual(result.returncode, 2)
        self.assertIn("--load", result.stderr)
        result = flotilla("timing", PAPER, "--out", os.path.join(WORK, "bad"), "--set",
                          "firmware.timing_budget.max_overruns=-1")
        self.assertEqual(result.returncode, 2, describe(result))
        self.assertIn("firmware.timing_budget.max_overruns", result.stderr)
        self.assertFalse(os.path.exists(os.path.join(WORK, "bad", "timing.json")))


if __name__ == "__main__":
    support.main(WORK)
