#!/usr/bin/python3
"""The plots of `tools/flotilla timing` (module use: plot_timing(out_dir, report, histograms)):
  timing_wakeup_histograms.png     each vessel's wake-up latency distribution beside cyclictest's
  timing_sensor_to_actuator.png    each vessel's sensor-to-actuator latency distribution (plant-measured)
Distributions are drawn from the fixed-bucket histograms as the fraction of samples above each
latency (log-log), which shows the tails.
  timing_compute_over_run.png      each vessel's compute time per second of the run (mean and max)
Lockstep runs draw the compute plot only. numpy and matplotlib (Agg, no pyplot) only.
"""

import os

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

DPI = 110


def _ccdf(buckets):
    """The fraction of samples above each latency (a survival curve, steps at bucket edges): it
    shows the tail that percentiles summarise."""
    rows = sorted(((float(lo), float(hi) if hi is not None else float(lo) * 1.1, int(c)) for lo, hi, c in buckets),
                  key=lambda b: b[0])
    total = sum(c for _, _, c in rows)
    xs, ys = [], []
    above = total
    for lo, hi, count in rows:
        xs.append(max(lo, 0.5))
        ys.append(above / total)
        above -= count
        xs.append(hi)
        ys.append(max(above / total, 0.5 / total))  # keep the last step visible on a log axis
    return xs, ys


def _histogram_axes(ax, title):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("latency (us)")
    ax.set_ylabel("fraction of samples above")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    for p, label in ((0.01, "p99"), (0.001, "p99.9")):
        ax.axhline(p, color="grey", lw=0.6, ls=":")
        ax.text(0.01, p, label, fontsize=7, color="grey", va="bottom", transform=ax.get_yaxis_transform())


def plot_timing(out_dir, report, histograms):
    written = []
    vessels = histograms["vessels"]
    realtime = report["clock"] == "realtime"
    if realtime:
        fig = Figure(figsize=(8, 5))
        ax = fig.add_subplot(1, 1, 1)
        for vid, h in sorted(vessels.items()):
            if h["wakeup"]["count"]:
                ax.plot(*_ccdf(h["wakeup"]["buckets"]), lw=1, label=f"vessel {vid} (p99 {h['wakeup']['p99']:.0f} us)")
        if "cyclictest" in histograms and histograms["cyclictest"]["count"]:
            c = histograms["cyclictest"]
            ax.plot(*_ccdf(c["buckets"]), lw=2, color="black", ls="--", label=f"cyclictest (p99 {c['p99']:.0f} us)")
        _histogram_axes(ax, f"Wake-up latency at {report['control_rate_hz']:g} Hz, SCHED_FIFO "
                            f"{report['fifo_priority']}, load {report['load']}")
        ax.legend(fontsize=8)
        written.append(_save(fig, out_dir, "timing_wakeup_histograms.png"))

        fig = Figure(figsize=(8, 5))
        ax = fig.add_subplot(1, 1, 1)
        for vid, h in sorted(vessels.items()):
            if h["s2a"] and h["s2a"]["count"]:
                ax.plot(*_ccdf(h["s2a"]["buckets"]), lw=1, label=f"vessel {vid} (p50 {h['s2a']['p50']:.0f} us)")
        ax.axvline(report["control_period_us"], color="red", ls=":", label="one control period")
        if "dds" in histograms:
            ax.axvline(histograms["dds"]["p50"], color="black", ls="--",
                       label=f"bare DDS round trip p50 ({histograms['dds']['p50']:.0f} us)")
        _histogram_axes(ax, "Sensor-to-actuator latency (plant send to answering command received)")
        ax.legend(fontsize=8)
        written.append(_save(fig, out_dir, "timing_sensor_to_actuator.png"))

    fig = Figure(figsize=(8, 5))
    ax = fig.add_subplot(1, 1, 1)
    for v in report["vessels"]:
        windows = v.get("compute_windows_us") or []
        if not windows:
            continue
        t = [(k + 1) * v["compute_window_s"] for k in range(len(windows))]
        line = ax.plot(t, [w[0] for w in windows], lw=1, label=f"vessel {v['id']} mean")[0]
        ax.plot(t, [w[1] for w in windows], lw=0.8, ls="--", color=line.get_color(), label=f"vessel {v['id']} max")
    ax.set_yscale("log")
    ax.set_xlabel("time since warm-up (s of control cycles)")
    ax.set_ylabel("compute time per step (us)")
    ax.set_title(f"Compute time over the run ({report['clock']} clock)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    written.append(_save(fig, out_dir, "timing_compute_over_run.png"))
    return written


def _save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    return path
