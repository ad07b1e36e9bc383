#!/usr/bin/python3
"""The timing report of `tools/flotilla timing`: reads what the processes of one run wrote and
builds timing.json, the verdict table, and the data of the plots.

Inputs (in the run's timing folder):
  vessel-<id>.json   each vessel's control thread (flotilla-vessel --timing-out)
  plant.json         sensor-to-actuator latency per vessel, measured by the plant
  cyclictest.json    cyclictest --json (real time only)
  cyclictest_spikes.txt  cyclictest's output: its --spike wake-ups, time-stamped (real time only)
  dds_pingpong.json  the bare DDS round trip (flotilla-dds-pingpong), its slow round trips too
Each vessel's overruns and late wake-ups are matched with the stalls that the baselines saw
(stall_attribution.py); the overrun verdict is on the unexplained ones, the raw count kept.
Percentiles everywhere are the upper edge of the fixed bucket that holds the p-th sample, capped
at the largest sample (the histograms' own rule; cyclictest's 1 us buckets are read the same way).
Only the standard library is used.
"""

import json
import os
import platform
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stall_attribution  # noqa: E402

PERCENTILES = (("p50", 0.50), ("p90", 0.90), ("p99", 0.99), ("p999", 0.999))
SUMMARY_KEYS = ("count", "mean", "p50", "p90", "p99", "p999", "max")


class TimingInputError(Exception):
    """A report file that is missing or malformed."""


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise TimingInputError(f"{path}: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise TimingInputError(f"{path}: not valid JSON ({e})") from None


def percentile_of_buckets(buckets, p, max_value):
    """buckets: [(lower, upper, count)] sorted by lower. The upper edge of the bucket holding the
    p-th sample, capped at max_value; 0 for no samples."""
    total = sum(c for _, _, c in buckets)
    if total == 0:
        return 0.0
    target = p * total
    cumulative = 0
    for _, upper, count in buckets:
        cumulative += count
        if cumulative >= target and cumulative > 0:
            return min(float(upper), float(max_value))
    return float(max_value)


def summary_of_buckets(buckets, max_value, mean=None):
    """A histogram summary {count, mean, p50, p90, p99, p999, max, buckets} from buckets."""
    buckets = sorted((float(lo), float(hi), int(c)) for lo, hi, c in buckets if int(c) > 0)
    count = sum(c for _, _, c in buckets)
    if mean is None:
        mean = sum((lo + hi) / 2.0 * c for lo, hi, c in buckets) / count if count else 0.0
    out = {"count": count, "mean": float(mean)}
    for name, p in PERCENTILES:
        out[name] = percentile_of_buckets(buckets, p, max_value)
    out["max"] = float(max_value) if count else 0.0
    out["buckets"] = [[lo, hi, c] for lo, hi, c in buckets]
    return out


def cyclictest_summary(path):
    """cyclictest --json (one thread): its wake-up latency histogram (1 us buckets) as a summary."""
    data = read_json(path)
    try:
        thread = data["thread"]["0"]
        histogram = thread["histogram"]
        buckets = [(int(us), int(us) + 1, int(n)) for us, n in histogram.items()]
        summary = summary_of_buckets(buckets, float(thread["max"]), float(thread["avg"]))
        summary["cycles"] = int(thread["cycles"])
        summary["min"] = float(thread["min"])
    except (KeyError, TypeError, ValueError) as e:
        raise TimingInputError(f"{path}: not a cyclictest --json file with one thread ({e})") from None
    return summary


def _histogram(obj, path, key):
    h = obj.get(key)
    if not isinstance(h, dict) or any(k not in h for k in SUMMARY_KEYS):
        raise TimingInputError(f"{path}: {key} is not a histogram summary")
    return h


def _clean(h):
    """A histogram summary without its buckets (for tables and timing.json's short form)."""
    return {k: h[k] for k in SUMMARY_KEYS}


def vessel_entry(vessel_report, vessel_path, plant_vessel):
    """The timing.json entry of one vessel: its control thread and the plant's view of its answers."""
    v = vessel_report
    wake = _histogram(v, vessel_path, "wakeup_latency_us")
    compute = _histogram(v, vessel_path, "compute_us")
    entry = {
        "id": int(v["vessel"]),
        "clock": v["clock"],
        "cycles": int(v["cycles"]),
        "measured_cycles": int(v["measured_cycles"]),
        "warmup_cycles": int(v["warmup_cycles"]),
        "overruns": int(v["overruns"]),
        "control_thread_allocations": int(v["control_thread_allocations"]),
        "control_thread_frees": int(v["control_thread_frees"]),
        "control_thread_page_faults": int(v["control_thread_minor_faults"]) + int(v["control_thread_major_faults"]),
        "control_thread_major_faults": int(v["control_thread_major_faults"]),
        "rss_kib": int(v["rss_kib"]),
        "threads": int(v["threads"]),
        "granted": v["granted"],
        "wakeup_latency_us": _clean(wake),
        "compute_us": _clean(compute),
        "period_us": _clean(_histogram(v, vessel_path, "period_us")),
        "sample_wait_us": _clean(_histogram(v, vessel_path, "sample_wait_us")),
        "sample_wait_timeouts": int(v["sample_wait_timeouts"]),
        "sensor_delivery_us": _clean(_histogram(v, vessel_path, "sensor_delivery_us")),
        "command_sent_us": _clean(_histogram(v, vessel_path, "command_sent_us")),
        # the transmit thread's work per step, and where the checkpoints' fsyncs ran
        "transmit_cycle_us": _clean(_histogram(v, vessel_path, "transmit_cycle_us")) if "transmit_cycle_us" in v else None,
        "durable_writes": v.get("durable_writes"),
        "compute_window_s": float(v.get("compute_window_s", 1.0)),
        "compute_windows_us": v.get("compute_windows_us", []),
    }
    if plant_vessel is not None:
        s2a = plant_vessel["sensor_to_actuator_us"]
        entry["sensor_to_actuator_us"] = _clean(s2a)
        entry["samples_sent"] = int(plant_vessel["samples_sent"])
        entry["answered"] = int(plant_vessel["answered"])
        entry["answered_late"] = int(plant_vessel["answered_late"])
        entry["unanswered"] = int(plant_vessel["unanswered"])
    return entry, wake, compute, (plant_vessel or {}).get("sensor_to_actuator_us")


def machine_info():
    """What bounds real-time latency here: CPUs, kernel, its preemption model (read from the boot
    log where the kernel allows; 'none' means a thread in a system call cannot be preempted, not
    even by SCHED_FIFO), and the hypervisor if any."""
    info = {"cpus": os.cpu_count(), "kernel": platform.release(), "preemption": None, "virtualization": None}
    try:
        log = subprocess.run(["dmesg"], capture_output=True, text=True, timeout=5).stdout
        m = re.search(r"Dynamic Preempt: (\w+)", log)
        if m:
            info["preemption"] = m.group(1)
        elif "PREEMPT_RT" in platform.version():
            info["preemption"] = "rt"
        hv = re.search(r"Hypervisor detected: (.+)", log)
        if hv:
            info["virtualization"] = hv.group(1).strip()
    except (OSError, subprocess.SubprocessError):
        pass
    if info["virtualization"] is None:
        try:
            with open("/proc/cpuinfo", encoding="utf-8") as f:
                if " hypervisor" in f.read():
                    info["virtualization"] = "yes"
        except OSError:
            pass
    return info


def _ratio(a, b):
    return a / b if b and b > 0 else None


def verdicts(report, budget):
    """Rows (check, vessel or None, value, limit, ok) against the scenario's budget. Lockstep
    runs judge compute-free checks only (no wall-clock timing)."""
    rows = []
    realtime = report["clock"] == "realtime"
    cyc_p99 = report.get("cyclictest", {}).get("wakeup_latency_us", {}).get("p99") if realtime else None
    dds_p50 = report.get("dds_round_trip_us", {}).get("p50") if realtime else None
    for v in report["vessels"]:
        vid = v["id"]
        rows.append(("control_thread_allocations", vid, v["control_thread_allocations"], budget["max_allocations"],
                     v["control_thread_allocations"] <= budget["max_allocations"]))
        rows.append(("control_thread_page_faults", vid, v["control_thread_page_faults"], budget["max_page_faults"],
                     v["control_thread_page_faults"] <= budget["max_page_faults"]))
        if not realtime:
            continue
        # the overruns that no baseline's stall explains (the raw count if nothing was attributed)
        unexplained = v.get("unexplained_overruns", v["overruns"])
        rows.append(("unexplained_overruns", vid, unexplained, budget["max_overruns"],
                     unexplained <= budget["max_overruns"]))
        if cyc_p99:
            limit = budget["wakeup_p99_vs_cyclictest"] * cyc_p99
            p99 = v["wakeup_latency_us"]["p99"]
            rows.append(("wakeup_latency_p99_us", vid, p99, limit, p99 <= limit))
        s2a = v.get("sensor_to_actuator_us")
        if s2a:
            limit = budget["sensor_to_actuator_p99_periods"] * report["control_period_us"]
            rows.append(("sensor_to_actuator_p99_us", vid, s2a["p99"], limit, s2a["p99"] <= limit))
            if dds_p50:
                limit = budget["sensor_to_actuator_p50_vs_dds"] * (dds_p50 + v["compute_us"]["p50"])
                rows.append(("sensor_to_actuator_p50_us", vid, s2a["p50"], limit, s2a["p50"] <= limit))
    return rows


def build_report(timing_dir, info, clock, load, duration_s, transport, extra=None):
    """timing.json's content from the files in timing_dir; raises TimingInputError."""
    budget = info["timing_budget"]
    period_us = 1e6 / float(info["control_rate_hz"])
    plant_path = os.path.join(timing_dir, "plant.json")
    plant = read_json(plant_path) if os.path.exists(plant_path) else {"vessels": []}
    plant_by_id = {int(p["id"]): p for p in plant.get("vessels", [])}
    report = {
        "scenario": info.get("name"),
        "clock": clock,
        "load": load,
        "duration_s": duration_s,
        "transport": transport,
        "control_rate_hz": float(info["control_rate_hz"]),
        "control_period_us": period_us,
        "fifo_priority": int(info["realtime"]["fifo_priority"]),
        "note": ("lockstep: the plant's tick releases every step, so wall-clock timing (wake-up, "
                 "period, sensor-to-actuator, overruns) has no meaning; only compute time, "
                 "allocations and page faults are reported") if clock == "lockstep" else
                "real time: every latency on CLOCK_MONOTONIC, counted after each vessel's warm-up",
        "vessels": [],
        "budget": budget,
        "machine": machine_info(),
    }
    histograms = {"vessels": {}}
    missing = []
    raws = {}
    for vid in info["vessel_ids"]:
        path = os.path.join(timing_dir, f"vessel-{int(vid)}.json")
        if not os.path.exists(path):
            missing.append(int(vid))
            continue
        raw = read_json(path)
        try:
            entry, wake, compute, s2a = vessel_entry(raw, path, plant_by_id.get(int(vid)) if clock == "realtime" else None)
        except (KeyError, TypeError, ValueError) as e:
            raise TimingInputError(f"{path}: missing or malformed field ({e})") from None
        if clock == "lockstep":
            for key in ("wakeup_latency_us", "period_us", "sample_wait_us", "sample_wait_timeouts", "overruns",
                        "sensor_delivery_us", "command_sent_us", "transmit_cycle_us"):
                entry.pop(key, None)
        report["vessels"].append(entry)
        raws[entry["id"]] = raw
        histograms["vessels"][entry["id"]] = {"wakeup": wake, "compute": compute, "s2a": s2a}
    report["vessels_missing"] = missing
    report["plant_rss_kib"] = plant.get("rss_kib")
    if clock == "realtime":
        cyc_path = os.path.join(timing_dir, "cyclictest.json")
        if os.path.exists(cyc_path):
            cyc = cyclictest_summary(cyc_path)
            histograms["cyclictest"] = cyc
            # The baseline's own missed periods: wake-ups later than one period (what the machine
            # does to any thread; a vessel cycle that late is an overrun).
            late = sum(c for lo, _, c in cyc["buckets"] if lo >= period_us)
            # the priority asked for on its command line, and the one its thread ran at (the
            # kernel's word, read by the launcher while it ran; None if not read)
            cmdline = str(read_json(cyc_path).get("cmdline:", "")).split()
            requested = [int(a[2:]) for a in cmdline if a.startswith("-p") and a[2:].isdigit()]
            spike = [float(a[8:]) for a in cmdline if a.startswith("--spike=") and a[8:].isdigit()]
            sched_path = os.path.join(timing_dir, "cyclictest_sched.json")
            observed = read_json(sched_path).get("observed_fifo_priority") if os.path.exists(sched_path) else None
            report["cyclictest"] = {"priority": observed, "priority_requested": requested[0] if requested else None,
                                    "interval_us": period_us,
                                    "cycles": cyc["cycles"], "wakeups_later_than_period": late,
                                    "wakeup_latency_us": _clean(cyc),
                                    "spike_threshold_us": spike[0] if spike else None}
        dds_path = os.path.join(timing_dir, "dds_pingpong.json")
        if os.path.exists(dds_path):
            dds = read_json(dds_path)
            rt = _histogram(dds, dds_path, "round_trip_us")
            histograms["dds"] = rt
            report["dds_round_trip_us"] = _clean(rt)
            report["dds_pingpong"] = {k: dds[k] for k in ("transport", "rate_hz", "fifo_priority", "sent", "answered",
                                                          "unanswered")}
            # answers twice or to a ping never sent (each ping's answer is flagged on its own)
            report["dds_pingpong"]["unexpected"] = dds.get("unexpected")
        report["ratios"] = ratios(report)
        attribute_stalls(report, raws, timing_dir, budget, period_us)
    if extra:
        report.update(extra)
    rows = verdicts(report, budget)
    report["verdicts"] = [{"check": c, "vessel": v, "value": val, "limit": lim, "pass": ok}
                          for c, v, val, lim, ok in rows]
    report["pass"] = bool(rows) and all(r[4] for r in rows) and not missing
    return report, histograms


def attribute_stalls(report, raws, timing_dir, budget, period_us):
    """Real time: the baselines' stalls merged (report["attribution"]), and each vessel's
    overruns and late wake-ups matched with them (stall_attribution.py). A late wake-up is one
    later than the budget's wake-up limit (wakeup_p99_vs_cyclictest x cyclictest's p99) or the
    vessel's logging threshold (a tenth of the period), whichever is larger."""
    stalls = []
    spikes_path = os.path.join(timing_dir, "cyclictest_spikes.txt")
    if os.path.exists(spikes_path):
        with open(spikes_path, encoding="utf-8", errors="replace") as f:
            stalls += stall_attribution.cyclictest_stalls(f.read())
    dds_path = os.path.join(timing_dir, "dds_pingpong.json")
    dds = read_json(dds_path) if os.path.exists(dds_path) else {}
    try:
        stalls += stall_attribution.pingpong_stalls(dds)
    except (KeyError, TypeError, ValueError) as e:
        raise TimingInputError(f"{dds_path}: malformed stalls ({e})") from None
    merged = stall_attribution.merge_stalls(stalls)
    margin_ns = int(round(period_us * 1e3))
    sources = {}
    for _, _, source, _ in stalls:
        sources[source] = sources.get(source, 0) + 1
    cyc = report.get("cyclictest", {})
    report["attribution"] = {
        "clock": "CLOCK_MONOTONIC", "units": "t, start, end: s; magnitude: us",
        "margin_us": margin_ns / 1e3,
        "cyclictest_spike_threshold_us": cyc.get("spike_threshold_us"),
        "dds_slow_threshold_us": dds.get("slow_threshold_us"),
        "dds_stalls_dropped": dds.get("stalls_dropped"),
        "stall_sources": sources,
        "covered_s": stall_attribution.covered_ns(merged, margin_ns) / 1e9,  # widened by the margin
        "stalls": [stall_attribution.stall_json(m) for m in merged],
    }
    cyc_p99 = cyc.get("wakeup_latency_us", {}).get("p99")
    budget_limit_us = budget["wakeup_p99_vs_cyclictest"] * cyc_p99 if cyc_p99 else 0.0
    for v in report["vessels"]:
        raw = raws[v["id"]]
        limit_us = max(budget_limit_us, float(raw.get("late_wakeup_threshold_us", period_us / 10.0)))
        try:
            v.update(stall_attribution.vessel_attribution(raw, merged, margin_ns, limit_us))
        except (KeyError, TypeError, ValueError) as e:
            raise TimingInputError(f"vessel {v['id']}: malformed events ({e})") from None


def ratios(report):
    """How the fleet compares with the baselines of the same run (worst vessel)."""
    out = {}
    cyc = report.get("cyclictest", {}).get("wakeup_latency_us")
    dds = report.get("dds_round_trip_us")
    vessels = report["vessels"]
    if not vessels:
        return out
    if cyc:
        out["wakeup_p99_vs_cyclictest_p99"] = max((_ratio(v["wakeup_latency_us"]["p99"], cyc["p99"]) or 0.0)
                                                  for v in vessels)
        out["wakeup_p50_vs_cyclictest_p50"] = max((_ratio(v["wakeup_latency_us"]["p50"], cyc["p50"]) or 0.0)
                                                  for v in vessels)
    s2a = [v for v in vessels if v.get("sensor_to_actuator_us")]
    if s2a:
        out["sensor_to_actuator_p99_vs_period"] = max(v["sensor_to_actuator_us"]["p99"] for v in s2a) / report["control_period_us"]
        if dds:
            out["sensor_to_actuator_p50_vs_dds_p50_plus_compute_p50"] = max(
                (_ratio(v["sensor_to_actuator_us"]["p50"], dds["p50"] + v["compute_us"]["p50"]) or 0.0) for v in s2a)
            out["firmware_path_adds_us_p50"] = max(v["sensor_to_actuator_us"]["p50"] - dds["p50"] for v in s2a)
    return out


def verdict_table(report):
    """The verdict table as text lines."""
    lines = [f"{'check':<28} {'vessel':>6} {'value':>12} {'limit':>12}  verdict"]
    for r in report["verdicts"]:
        value, limit = r["value"], r["limit"]
        fmt = (lambda x: f"{x:.1f}") if isinstance(value, float) or isinstance(limit, float) else str
        lines.append(f"{r['check']:<28} {r['vessel'] if r['vessel'] is not None else '-':>6} "
                     f"{fmt(value):>12} {fmt(limit):>12}  {'pass' if r['pass'] else 'FAIL'}")
    if report.get("vessels_missing"):
        lines.append(f"missing timing reports of vessels {report['vessels_missing']}: FAIL")
    return lines


def side_by_side(report):
    """Wake-up, compute and sensor-to-actuator percentiles of every vessel beside the baselines."""
    keys = ("p50", "p90", "p99", "p999", "max")
    lines = [f"{'latency (us)':<34}" + "".join(f"{k:>9}" for k in keys)]

    def row(name, h):
        lines.append(f"{name:<34}" + "".join(f"{h[k]:>9.1f}" for k in keys))

    if "cyclictest" in report:
        row("cyclictest wake-up (baseline)", report["cyclictest"]["wakeup_latency_us"])
    if "dds_round_trip_us" in report:
        row("bare DDS round trip (baseline)", report["dds_round_trip_us"])
    for v in report["vessels"]:
        if "wakeup_latency_us" in v:
            row(f"vessel {v['id']} wake-up", v["wakeup_latency_us"])
        row(f"vessel {v['id']} compute", v["compute_us"])
        if v.get("sensor_delivery_us"):
            row(f"vessel {v['id']}   plant -> vessel delivery", v["sensor_delivery_us"])
            row(f"vessel {v['id']}   plant send -> command sent", v["command_sent_us"])
        if v.get("transmit_cycle_us"):
            fsync = " (+fsync)" if v.get("durable_writes") == "transmit_thread" else ""
            row(f"vessel {v['id']} transmit cycle{fsync}", v["transmit_cycle_us"])
        if v.get("sensor_to_actuator_us"):
            row(f"vessel {v['id']} sensor-to-actuator", v["sensor_to_actuator_us"])
    return lines
