"""Overruns and late wake-ups attributed to the machine: which of a vessel's timing events fall
in a stall that the same run's baselines saw (part of the timing report, timing_report.py).

Every time here is CLOCK_MONOTONIC, one clock for every process of the machine:
  vessel events    each vessel's control thread logs every overrun (t = the cycle's end,
                   late = past its next deadline, missed = deadlines skipped) and every wake-up
                   later than a tenth of the period (t = the wake-up, late = past its deadline),
                   in ns (vessel-<id>.json "events").
  cyclictest       --spike=T records each wake-up later than T us with its wake-up time on its
                   clock (CLOCK_MONOTONIC, the default), in us: the stall is [wake - latency, wake].
  DDS ping-pong    each round trip longer than its --slow-us (send to answer, mapped from the
                   wall clock to CLOCK_MONOTONIC) and each send that woke that late ("stalls", ns).
The baselines' stalls are merged into intervals (overlapping ones joined). A vessel event is
"explained" if its own span [t - late, t] overlaps a merged stall widened by the margin on each
side (one control period by default: a baseline samples the machine once a period, so it sees a
stall at most a period away from where it began or ended). Explained events are listed with their
stall; the others are "unexplained". Only the standard library is used.
"""

import bisect
import re

SPIKE_LINE = re.compile(r"Spike:\s*(\d+):\s*TS:\s*(\d+)")
NS_PER_US = 1000


def cyclictest_stalls(text):
    """Stalls [(start_ns, end_ns, source, magnitude_us)] from cyclictest --spike's output lines
    ("T: 0 Spike:    1234: TS:  32510843620": latency and wake-up time in us)."""
    stalls = []
    for m in SPIKE_LINE.finditer(text):
        latency_us, wake_us = int(m.group(1)), int(m.group(2))
        end_ns = wake_us * NS_PER_US
        stalls.append((end_ns - latency_us * NS_PER_US, end_ns, "cyclictest", float(latency_us)))
    return stalls


def pingpong_stalls(dds):
    """Stalls from the ping-pong's report ("stalls": [{kind, start_ns, end_ns}])."""
    out = []
    for s in dds.get("stalls", []):
        start, end = int(s["start_ns"]), int(s["end_ns"])
        out.append((start, end, f"dds_pingpong:{s['kind']}", (end - start) / NS_PER_US))
    return out


def merge_stalls(stalls):
    """Overlapping stalls joined: [{start_ns, end_ns, sources, magnitude_us}] sorted by start;
    sources in order of first appearance, magnitude the largest of the joined ones."""
    merged = []
    for start, end, source, magnitude in sorted(stalls, key=lambda s: (s[0], s[1])):
        if merged and start <= merged[-1]["end_ns"]:
            m = merged[-1]
            m["end_ns"] = max(m["end_ns"], end)
            m["magnitude_us"] = max(m["magnitude_us"], magnitude)
            if source not in m["sources"]:
                m["sources"].append(source)
        else:
            merged.append({"start_ns": start, "end_ns": end, "sources": [source], "magnitude_us": magnitude})
    return merged


def covered_ns(merged, margin_ns):
    """How much time the merged stalls, each widened by margin_ns on each side, cover together:
    the chance that an event at a random time would be called explained is this over the run."""
    total, reach_end = 0, None
    for s in merged:
        start, end = s["start_ns"] - margin_ns, s["end_ns"] + margin_ns
        if reach_end is not None and start < reach_end:
            start = reach_end
        if end > start:
            total += end - start
            reach_end = end
    return total


def find_stall(merged, starts, span_start_ns, span_end_ns, margin_ns):
    """The merged stall (sorted, disjoint; starts = their start_ns) that overlaps the span
    [span_start_ns, span_end_ns] once widened by margin_ns on each side, the largest if several
    do; None if none does."""
    best = None
    # the stalls that start before the widened span ends, latest first; disjoint stalls sorted by
    # start are sorted by end too, so the first that ends before the span begins ends the search
    k = bisect.bisect_right(starts, span_end_ns + margin_ns)
    while k > 0 and merged[k - 1]["end_ns"] + margin_ns >= span_start_ns:
        k -= 1
        if best is None or merged[k]["magnitude_us"] > best["magnitude_us"]:
            best = merged[k]
    return best


def stall_json(s):
    return {"source": "+".join(s["sources"]), "start": s["start_ns"] / 1e9, "end": s["end_ns"] / 1e9,
            "magnitude": s["magnitude_us"]}


def attribute(events, merged, margin_ns):
    """(explained, unexplained) of events [{t_ns, late_ns, missed}]: explained ones as
    {t (s), magnitude (us), missed, stall: {source, start (s), end (s), magnitude (us)}}."""
    starts = [s["start_ns"] for s in merged]
    explained, unexplained = [], []
    for e in events:
        t, late = int(e["t_ns"]), max(0, int(e["late_ns"]))
        stall = find_stall(merged, starts, t - late, t, margin_ns)
        if stall is None:
            unexplained.append(e)
        else:
            explained.append({"t": t / 1e9, "magnitude": late / NS_PER_US, "missed": int(e.get("missed", 0)),
                              "stall": stall_json(stall)})
    return explained, unexplained


def vessel_attribution(raw, merged, margin_ns, late_wakeup_limit_us):
    """The attribution fields of one vessel's timing.json entry from its report (raw): the raw
    overrun count kept, the unexplained ones (those in dropped events included: nothing can
    explain them), the explained ones with their stall; the same for wake-ups later than
    late_wakeup_limit_us (raw: those logged)."""
    events = raw.get("events", [])
    overruns = [e for e in events if e["kind"] == "overrun"]
    limit_ns = late_wakeup_limit_us * NS_PER_US
    late = [e for e in events if e["kind"] == "late_wakeup" and int(e["late_ns"]) > limit_ns]
    explained_o, unexplained_o = attribute(overruns, merged, margin_ns)
    explained_w, unexplained_w = attribute(late, merged, margin_ns)
    raw_overruns = int(raw["overruns"])
    logged = sum(int(e["missed"]) for e in overruns)
    dropped = int(raw.get("events_dropped_overruns", 0))
    # a vessel report without events (or one that lost some): the missing overruns are unexplained
    not_logged = max(dropped, raw_overruns - logged)
    return {
        "overruns": raw_overruns,
        "unexplained_overruns": sum(int(e["missed"]) for e in unexplained_o) + not_logged,
        "explained_overruns": explained_o,
        "late_wakeup_limit_us": float(late_wakeup_limit_us),
        "late_wakeups": len(late),
        "unexplained_late_wakeups": len(unexplained_w),
        "explained_late_wakeups": explained_w,
        "events_dropped": int(raw.get("events_dropped", 0)),
    }


def attribution_table(report):
    """Raw and unexplained overruns and late wake-ups per vessel, side by side, as text lines."""
    a = report.get("attribution")
    if not a:
        return []
    lines = [f"stalls seen by the baselines: {len(a['stalls'])} "
             f"({', '.join(f'{k} {n}' for k, n in a['stall_sources'].items()) or 'none'}); "
             f"margin {a['margin_us']:.0f} us; widened, they cover {a['covered_s']:.2f} s of the run",
             f"{'vessel':>6} {'overruns':>9} {'unexplained':>12} {'late wake-ups':>14} {'unexplained':>12}"
             f" {'(limit us)':>11}"]
    for v in report["vessels"]:
        if "unexplained_overruns" not in v:
            continue
        lines.append(f"{v['id']:>6} {v['overruns']:>9} {v['unexplained_overruns']:>12} {v['late_wakeups']:>14} "
                     f"{v['unexplained_late_wakeups']:>12} {v['late_wakeup_limit_us']:>11.0f}")
    return lines
