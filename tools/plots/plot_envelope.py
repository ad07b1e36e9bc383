#!/usr/bin/python3
"""The survival envelope of a fault campaign's sweeps (tools/flotilla faults writes envelope.json):
  envelope.png   one panel per sweep: x the swept value, the max tracking error after the fault (log
                 scale, left) and the min separation (right), a passed point green, a failed one a
                 red x, a vertical line at the envelope (the largest value survived)
With --before, a second campaign folder (say, before a fix) is drawn in the same panels (dashed,
grey) under this one (solid), and a before/after table of the envelope values is printed and
written next to the PNG (same name, .md).

    /usr/bin/python3 tools/plots/plot_envelope.py AFTER_DIR [--before BEFORE_DIR] --out PNG
    exit 0 ok, 2 unusable input

As a module: load_envelope(dir) -> the envelope.json document (EnvelopeInputError if unusable);
plot_envelope(after, out_png, before=None) -> out_png; compare_table(after, before) -> Markdown.
numpy and matplotlib (Agg, no pyplot) only.
"""

import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402

DPI = 110
FLOOR_M = 1e-4  # the lowest error drawn on the log axis
PASS_COLOUR, FAIL_COLOUR, BEFORE_COLOUR = "tab:green", "tab:red", "0.55"


class EnvelopeInputError(Exception):
    """A campaign folder without a usable envelope.json."""


def load_envelope(out_dir):
    """The envelope.json document of a campaign output folder."""
    path = os.path.join(out_dir, "envelope.json")
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        raise EnvelopeInputError(f"{path}: {e.strerror} (a campaign with sweep cases writes it)") from None
    except ValueError as e:
        raise EnvelopeInputError(f"{path}: not JSON: {e}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("sweeps"), list):
        raise EnvelopeInputError(f"{path}: sweeps: missing or not a list")
    for k, s in enumerate(doc["sweeps"]):
        for key in ("case", "parameter", "values", "pass", "envelope", "points"):
            if not isinstance(s, dict) or key not in s:
                raise EnvelopeInputError(f"{path}: sweeps[{k}].{key}: missing")
    return doc


def _value_text(value):
    if value is None:
        return "none"
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return repr(value) if isinstance(value, float) else str(value)


def _finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def envelope_text(sweep, unit=False):
    """The largest value survived of one sweep, in words (with its unit if asked)."""
    u = f" {sweep['unit']}" if unit and sweep.get("unit") else ""
    if not sweep["values"]:
        return "none (no point ran)"
    if sweep["envelope"] is None:
        return f"none (the smallest, {_value_text(sweep['values'][0])}{u}, failed)"
    return _value_text(sweep["envelope"]) + u + (" (all passed)" if sweep.get("all_passed") else "")


def _draw(ax, twin, sweep, before):
    """One campaign's sweep on a panel: error (left, log), separation (right), envelope line."""
    points = sweep["points"]
    xs = [p["value"] for p in points]
    style = "--" if before else "-"
    err_colour = BEFORE_COLOUR if before else "tab:blue"
    sep_colour = BEFORE_COLOUR if before else "tab:purple"
    label = " (before)" if before else ""
    errors = [max(p["max_error_after_fault_m"], FLOOR_M) if _finite(p.get("max_error_after_fault_m")) else math.nan
              for p in points]
    seps = [p["min_separation_m"] if _finite(p.get("min_separation_m")) else math.nan for p in points]
    ax.plot(xs, errors, style, color=err_colour, lw=1.4, label=f"max error after fault{label}")
    twin.plot(xs, seps, style, color=sep_colour, lw=1.0, alpha=0.8, label=f"min separation{label}")
    top = blended_transform_factory(ax.transData, ax.transAxes)
    for p, e, d in zip(points, errors, seps):
        colour = BEFORE_COLOUR if before else (PASS_COLOUR if p["pass"] else FAIL_COLOUR)
        marker = "o" if p["pass"] else "x"
        if math.isnan(e):  # no finite error (a lost vessel): drawn at the top edge
            ax.plot([p["value"]], [0.97], marker=marker, color=colour, ms=8, mew=2, transform=top, clip_on=False)
        else:
            ax.plot([p["value"]], [e], marker=marker, color=colour, ms=7 if p["pass"] else 8, mew=2,
                    mfc="none" if before else colour)
        if not math.isnan(d):
            twin.plot([p["value"]], [d], marker="s" if p["pass"] else "x", color=colour, ms=4, mew=1.5,
                      mfc="none")
    if sweep["envelope"] is not None:
        ax.axvline(sweep["envelope"], color=BEFORE_COLOUR if before else "black", ls=style, lw=1.2,
                   label=f"envelope {envelope_text(sweep)}{label}")
    else:
        ax.text(0.02, 0.90 if before else 0.80, f"no value survived{label}", transform=ax.transAxes,
                color=BEFORE_COLOUR if before else FAIL_COLOUR, fontsize=8)


def plot_envelope(after, out_png, before=None):
    """One panel per sweep of `after` (and of `before` not in it), `before` dashed and grey."""
    sweeps = [s["case"] for s in after["sweeps"]]
    if before is not None:
        sweeps += [s["case"] for s in before["sweeps"] if s["case"] not in sweeps]
    by_case = {s["case"]: s for s in after["sweeps"]}
    before_case = {s["case"]: s for s in before["sweeps"]} if before is not None else {}
    n = max(1, len(sweeps))
    cols = 1 if n == 1 else 2
    rows = (n + cols - 1) // cols
    fig = Figure(figsize=(6.5 * cols, 4.2 * rows))
    for k, case in enumerate(sweeps):
        ax = fig.add_subplot(rows, cols, k + 1)
        twin = ax.twinx()
        ax.set_yscale("log")
        ref = by_case.get(case) or before_case[case]
        if case in before_case:
            _draw(ax, twin, before_case[case], before=True)
        if case in by_case:
            _draw(ax, twin, by_case[case], before=False)
        unit = f" ({ref['unit']})" if ref.get("unit") else ""
        ax.set_xlabel(f"{ref['parameter']}{unit}")
        ax.set_ylabel("max |p_i - p_di| after fault (m)")
        twin.set_ylabel("min separation (m)")
        ax.set_title(f"{case}: survived up to {envelope_text(ref, unit=True)}", fontsize=10)
        ax.grid(True, alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        h2, l2 = twin.get_legend_handles_labels()
        ax.legend(handles + h2, labels + l2, fontsize=7, loc="lower right")
    if not sweeps:
        fig.add_subplot(1, 1, 1).text(0.5, 0.5, "no sweep", ha="center")
    fig.tight_layout()
    fig.savefig(out_png, dpi=DPI)
    return out_png


def compare_table(after, before=None):
    """Markdown: per sweep its largest value survived (and before it, with --before)."""
    by_case = {s["case"]: s for s in after["sweeps"]}
    if before is None:
        lines = ["| sweep | parameter | values tried | largest value survived |", "|---|---|---|---|"]
        for s in after["sweeps"]:
            unit = f" ({s['unit']})" if s.get("unit") else ""
            lines.append(f"| {s['case']} | {s['parameter']}{unit} | {', '.join(_value_text(v) for v in s['values'])} | "
                         f"{envelope_text(s)} |")
        return "\n".join(lines) + "\n"
    before_case = {s["case"]: s for s in before["sweeps"]}
    lines = ["| sweep | parameter | before | after | change |", "|---|---|---|---|---|"]
    for case in list(by_case) + [c for c in before_case if c not in by_case]:
        a, b = by_case.get(case), before_case.get(case)
        ref = a or b
        a_text = envelope_text(a) if a else "not run"
        b_text = envelope_text(b) if b else "not run"
        if a is None or b is None:
            change = "-"
        else:
            rank = {v: i for i, v in enumerate(sorted(set(a["values"]) | set(b["values"])))}
            ra = -1 if a["envelope"] is None else rank[a["envelope"]]
            rb = -1 if b["envelope"] is None else rank[b["envelope"]]
            change = "better" if ra > rb else "worse" if ra < rb else "same"
        unit = f" ({ref['unit']})" if ref.get("unit") else ""
        lines.append(f"| {case} | {ref['parameter']}{unit} | {b_text} | {a_text} | {change} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description="Draw the survival envelope of a fault campaign's sweeps "
                                                 "(envelope.json of its output folder).")
    parser.add_argument("after", metavar="AFTER_DIR", help="campaign output folder (tools/flotilla faults --out)")
    parser.add_argument("--before", metavar="BEFORE_DIR", help="an earlier campaign folder, drawn dashed and grey")
    parser.add_argument("--out", required=True, metavar="PNG", help="the PNG to write")
    args = parser.parse_args(argv)
    try:
        after = load_envelope(args.after)
        before = load_envelope(args.before) if args.before else None
    except EnvelopeInputError as e:
        print(f"plot_envelope: {e}", file=sys.stderr)
        return 2
    out_dir = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(out_dir, exist_ok=True)
    plot_envelope(after, args.out, before)
    table = compare_table(after, before)
    print(table, end="")
    written = [args.out]
    if before is not None:
        md = os.path.splitext(args.out)[0] + ".md"
        with open(md, "w", encoding="utf-8") as f:
            f.write(f"# Survival envelope: before ({args.before}) and after ({args.after})\n\n" + table)
        written.append(md)
    print(f"wrote {' and '.join(written)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
