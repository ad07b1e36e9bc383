#!/usr/bin/python3
"""Tests of the timing report's attribution of overruns and late wake-ups to the stalls that the
same run's baselines saw (tools/timing/stall_attribution.py and its use in timing_report.py), on
synthetic inputs where attribution must and must not happen. No fleet, no DDS, no cyclictest.
"""
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import system_test_support as support  # noqa: E402
from system_test_support import SOURCE_DIR  # noqa: E402

sys.path.insert(0, os.path.join(SOURCE_DIR, "tools", "timing"))
import stall_attribution as sa  # noqa: E402
import timing_report  # noqa: E402

WORK = tempfile.mkdtemp(prefix="flotilla-timing-attribution-test-")
MS = 1_000_000  # ns
PERIOD_NS = 10 * MS
T0 = 5_000_000 * MS  # an arbitrary CLOCK_MONOTONIC origin (5000 s)
BUDGET = {"wakeup_p99_vs_cyclictest": 1.5, "sensor_to_actuator_p99_periods": 1.0,
          "sensor_to_actuator_p50_vs_dds": 2.0, "max_overruns": 0, "max_allocations": 0, "max_page_faults": 0}


def overrun(t_ns, late_ns, missed=1):
    return {"kind": "overrun", "t_ns": t_ns, "late_ns": late_ns, "missed": missed}


def late_wakeup(t_ns, late_ns):
    return {"kind": "late_wakeup", "t_ns": t_ns, "late_ns": late_ns, "missed": 0}


def spike_line(latency_us, wake_ns):
    return f"T: 0 Spike: {latency_us:>8}: TS: {wake_ns // 1000:>12}\n"


class Stalls(unittest.TestCase):
    def test_cyclictest_spikes_are_stalls_ending_at_the_wake_up(self):
        text = "T: 0 ( 1234) P:70 I:10000 C: 100 Min: 20 Act: 30 Avg: 31 Max: 12000\n\n" + \
               spike_line(12000, T0 + 50 * MS) + spike_line(1500, T0 + 90 * MS)
        stalls = sa.cyclictest_stalls(text)
        self.assertEqual(stalls, [(T0 + 38 * MS, T0 + 50 * MS, "cyclictest", 12000.0),
                                  (T0 + 88_500_000, T0 + 90 * MS, "cyclictest", 1500.0)])
        self.assertEqual(sa.cyclictest_stalls("no spikes here\n"), [])

    def test_pingpong_stalls_are_read_with_their_kind(self):
        dds = {"stalls": [{"kind": "round_trip", "start_ns": T0, "end_ns": T0 + 3 * MS}]}
        self.assertEqual(sa.pingpong_stalls(dds), [(T0, T0 + 3 * MS, "dds_pingpong:round_trip", 3000.0)])
        self.assertEqual(sa.pingpong_stalls({}), [])

    def test_overlapping_stalls_are_merged_and_disjoint_ones_kept(self):
        merged = sa.merge_stalls([(T0 + 40 * MS, T0 + 60 * MS, "b", 20000.0),
                                  (T0, T0 + 10 * MS, "a", 10000.0),
                                  (T0 + 5 * MS, T0 + 12 * MS, "b", 7000.0),
                                  (T0 + 60 * MS, T0 + 61 * MS, "a", 1000.0)])
        self.assertEqual(merged, [
            {"start_ns": T0, "end_ns": T0 + 12 * MS, "sources": ["a", "b"], "magnitude_us": 10000.0},
            {"start_ns": T0 + 40 * MS, "end_ns": T0 + 61 * MS, "sources": ["b", "a"], "magnitude_us": 20000.0}])


    def test_the_time_covered_counts_overlapping_widened_stalls_once(self):
        merged = sa.merge_stalls([(T0, T0 + 2 * MS, "a", 2000.0), (T0 + 5 * MS, T0 + 6 * MS, "b", 1000.0),
                                  (T0 + 50 * MS, T0 + 51 * MS, "c", 1000.0)])
        self.assertEqual(sa.covered_ns(merged, 0), 4 * MS)
        # widened by 2 ms: [-2, 8] and [48, 53] ms
        self.assertEqual(sa.covered_ns(merged, 2 * MS), 15 * MS)
        self.assertEqual(sa.covered_ns([], PERIOD_NS), 0)


class Attribution(unittest.TestCase):
    # one stall seen by cyclictest: [T0 + 100 ms, T0 + 120 ms]
    merged = sa.merge_stalls([(T0 + 100 * MS, T0 + 120 * MS, "cyclictest", 20000.0)])

    def attributed(self, event, margin_ns=PERIOD_NS):
        explained, unexplained = sa.attribute([event], self.merged, margin_ns)
        self.assertEqual(len(explained) + len(unexplained), 1)
        return explained[0] if explained else None

    def test_an_event_inside_a_stall_is_explained_by_it(self):
        e = self.attributed(overrun(T0 + 118 * MS, 5 * MS))
        self.assertIsNotNone(e)
        self.assertEqual(e["stall"], {"source": "cyclictest", "start": (T0 + 100 * MS) / 1e9,
                                      "end": (T0 + 120 * MS) / 1e9, "magnitude": 20000.0})
        self.assertAlmostEqual(e["t"], (T0 + 118 * MS) / 1e9)
        self.assertEqual(e["magnitude"], 5000.0)

    def test_an_event_whose_span_overlaps_the_stall_is_explained(self):
        # woke 15 ms late at T0 + 125 ms: its span [110, 125] ms overlaps the stall's end
        self.assertIsNotNone(self.attributed(late_wakeup(T0 + 125 * MS, 15 * MS), margin_ns=0))

    def test_within_the_margin_explained_beyond_it_not(self):
        # spans [128, 129] ms and [131, 132] ms: 8 ms and 11 ms after the stall, margin 10 ms
        self.assertIsNotNone(self.attributed(overrun(T0 + 129 * MS, 1 * MS)))
        self.assertIsNone(self.attributed(overrun(T0 + 132 * MS, 1 * MS)))
        # and before it: span [88, 89] ms ends 11 ms before the stall begins
        self.assertIsNone(self.attributed(overrun(T0 + 89 * MS, 1 * MS)))
        self.assertIsNotNone(self.attributed(overrun(T0 + 91 * MS, 1 * MS)))
        # with no margin, only an overlap
        self.assertIsNone(self.attributed(overrun(T0 + 129 * MS, 1 * MS), margin_ns=0))

    def test_no_stalls_explain_nothing(self):
        explained, unexplained = sa.attribute([overrun(T0, MS)], [], PERIOD_NS)
        self.assertEqual((explained, len(unexplained)), ([], 1))

    def test_the_largest_of_several_stalls_in_reach_is_named(self):
        merged = sa.merge_stalls([(T0, T0 + 2 * MS, "a", 2000.0), (T0 + 5 * MS, T0 + 30 * MS, "b", 25000.0),
                                  (T0 + 31 * MS, T0 + 32 * MS, "c", 1000.0)])
        explained, _ = sa.attribute([overrun(T0 + 31 * MS, 30 * MS)], merged, 0)
        self.assertEqual(explained[0]["stall"]["source"], "b")


class VesselFields(unittest.TestCase):
    merged = sa.merge_stalls([(T0 + 100 * MS, T0 + 120 * MS, "cyclictest", 20000.0)])

    def test_raw_counts_are_kept_and_unexplained_ones_counted_with_their_missed_deadlines(self):
        raw = {"overruns": 5, "events_dropped": 0, "events_dropped_overruns": 0,
               "events": [overrun(T0 + 115 * MS, 3 * MS, missed=2),  # explained
                          overrun(T0 + 500 * MS, 1 * MS, missed=3),  # unexplained
                          late_wakeup(T0 + 110 * MS, 9 * MS),        # explained
                          late_wakeup(T0 + 700 * MS, 4 * MS),        # unexplained
                          late_wakeup(T0 + 800 * MS, 2 * MS)]}       # below the 3 ms limit
        v = sa.vessel_attribution(raw, self.merged, PERIOD_NS, 3000.0)
        self.assertEqual(v["overruns"], 5)
        self.assertEqual(v["unexplained_overruns"], 3)
        self.assertEqual([e["missed"] for e in v["explained_overruns"]], [2])
        self.assertEqual(v["late_wakeups"], 2)
        self.assertEqual(v["unexplained_late_wakeups"], 1)
        self.assertEqual(len(v["explained_late_wakeups"]), 1)
        self.assertEqual(v["late_wakeup_limit_us"], 3000.0)

    def test_overruns_not_in_the_log_are_unexplained(self):
        raw = {"overruns": 7, "events_dropped": 4, "events_dropped_overruns": 6,
               "events": [overrun(T0 + 115 * MS, 3 * MS, missed=1)]}
        v = sa.vessel_attribution(raw, self.merged, PERIOD_NS, 1000.0)
        self.assertEqual((v["overruns"], v["unexplained_overruns"], v["events_dropped"]), (7, 6, 4))
        # a report without any events: nothing can be explained
        v = sa.vessel_attribution({"overruns": 2}, self.merged, PERIOD_NS, 1000.0)
        self.assertEqual((v["unexplained_overruns"], v["explained_overruns"]), (2, []))


def histogram(count=10, value=50.0):
    return {"count": count, "mean": value, "p50": value, "p90": value, "p99": value, "p999": value, "max": value,
            "buckets": [[value - 1, value, count]]}


def vessel_report(vid, events, overruns):
    h = histogram()
    return {"vessel": vid, "clock": "realtime", "cycles": 1000, "warmup_cycles": 100, "measured_cycles": 900,
            "overruns": overruns, "control_thread_allocations": 0, "control_thread_frees": 0,
            "control_thread_minor_faults": 0, "control_thread_major_faults": 0, "rss_kib": 1000, "threads": 9,
            "granted": {"memory_locked": True, "fifo": True, "warnings": []},
            "wakeup_latency_us": h, "compute_us": h, "period_us": histogram(10, 10000.0), "sample_wait_us": h,
            "sensor_delivery_us": h, "command_sent_us": h, "sample_wait_timeouts": 0,
            "late_wakeup_threshold_us": 1000.0, "events_capacity": 4096, "events_dropped": 0,
            "events_dropped_overruns": 0, "events": events}


class ReportOnSyntheticRun(unittest.TestCase):
    """build_report on a run's files: the verdict follows the unexplained overruns, not the raw."""

    def build(self, name, vessel_events):
        d = os.path.join(WORK, name)
        os.makedirs(d)
        for vid, (events, overruns) in vessel_events.items():
            with open(os.path.join(d, f"vessel-{vid}.json"), "w") as f:
                json.dump(vessel_report(vid, events, overruns), f)
        with open(os.path.join(d, "cyclictest.json"), "w") as f:
            json.dump({"cmdline:": "cyclictest -t1 -p70 -i10000 --spike=1000",
                       "thread": {"0": {"histogram": {"40": 99, "20000": 1}, "cycles": 100,
                                        "min": 20, "max": 20000, "avg": 240}}}, f)
        with open(os.path.join(d, "cyclictest_spikes.txt"), "w") as f:
            f.write(spike_line(20000, T0 + 120 * MS))  # the stall [100, 120] ms
        with open(os.path.join(d, "dds_pingpong.json"), "w") as f:
            json.dump({"transport": "shm", "rate_hz": 100, "fifo_priority": 60, "sent": 10, "answered": 10,
                       "unanswered": 0, "unexpected": 0, "round_trip_us": histogram(), "slow_threshold_us": 2000,
                       "stalls_dropped": 0,
                       "stalls": [{"kind": "round_trip", "start_ns": T0 + 300 * MS, "end_ns": T0 + 304 * MS}]}, f)
        info = {"name": "synthetic", "timing_budget": BUDGET, "control_rate_hz": 100.0,
                "realtime": {"fifo_priority": 70}, "vessel_ids": list(vessel_events)}
        report, _ = timing_report.build_report(d, info, "realtime", "none", 10.0, "shm")
        return report

    def test_explained_overruns_pass_the_verdict_and_unexplained_ones_fail_it(self):
        report = self.build("mixed", {
            1: ([overrun(T0 + 118 * MS, 8 * MS), overrun(T0 + 305 * MS, 2 * MS)], 2),  # both in stalls
            2: ([overrun(T0 + 118 * MS, 8 * MS), overrun(T0 + 700 * MS, 2 * MS)], 2)})  # one outside
        a = report["attribution"]
        self.assertEqual(a["stall_sources"], {"cyclictest": 1, "dds_pingpong:round_trip": 1})
        self.assertEqual(a["margin_us"], 10000.0)
        self.assertEqual(a["cyclictest_spike_threshold_us"], 1000.0)
        v = {x["id"]: x for x in report["vessels"]}
        self.assertEqual((v[1]["overruns"], v[1]["unexplained_overruns"]), (2, 0))
        self.assertEqual((v[2]["overruns"], v[2]["unexplained_overruns"]), (2, 1))
        self.assertEqual([e["stall"]["source"] for e in v[1]["explained_overruns"]],
                         ["cyclictest", "dds_pingpong:round_trip"])
        rows = {(r["check"], r["vessel"]): r for r in report["verdicts"]}
        self.assertTrue(rows[("unexplained_overruns", 1)]["pass"])
        self.assertFalse(rows[("unexplained_overruns", 2)]["pass"])
        self.assertEqual(rows[("unexplained_overruns", 2)]["value"], 1)
        self.assertFalse(report["pass"])
        table = "\n".join(sa.attribution_table(report))
        self.assertIn("stalls seen by the baselines: 2", table)
        # late wake-up limit: the budget's 1.5 x cyclictest p99 (41 us) is below the vessel's 1 ms
        self.assertEqual(v[1]["late_wakeup_limit_us"], 1000.0)

    def test_an_overrun_far_from_every_stall_is_unexplained(self):
        report = self.build("far", {1: ([overrun(T0 + 900 * MS, 1 * MS)], 1)})
        v = report["vessels"][0]
        self.assertEqual((v["overruns"], v["unexplained_overruns"], v["explained_overruns"]), (1, 1, []))


if __name__ == "__main__":
    support.main(WORK)
