#!/usr/bin/python3
"""The timeline plot of one fault-campaign case (module use: plot_case(run_dir, case, figures)):
  timeline.png   min pairwise distance, max tracking error and each vessel's mode over time,
                 with the fault windows shaded (a fault a sweep point left out: grey, hatched)
                 and a dashed red line where a vessel was lost
numpy and matplotlib (Agg, no pyplot) only.
"""

import os

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

DPI = 110
MODE_LEVEL = {"waiting": 0, "nominal": 1, "degraded": 2, "failsafe": 3}


def plot_case(run_dir, case_name, errors, figures, vessel_ids, duration_s):
    """errors: {t: (max error, min distance)} (campaign.read_errors)."""
    ts = sorted(errors)
    fig = Figure(figsize=(9, 8))
    axes = [fig.add_subplot(3, 1, k + 1) for k in range(3)]
    lost = [e for e in figures.get("lost_vessels") or [] if isinstance(e.get("t_s"), (int, float))]
    for ax in axes:
        for w in figures["fault_windows"]:
            if w.get("left_out"):
                ax.axvspan(w["start_s"], w["end_s"], color="0.6", alpha=0.12, hatch="//", fill=False)
            else:
                ax.axvspan(w["start_s"], w["end_s"], color="tab:red", alpha=0.12)
        for e in lost:
            ax.axvline(e["t_s"], color="tab:red", ls="--", lw=1.0)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, duration_s)
    axes[0].plot(ts, [errors[t][1] for t in ts], color="tab:blue")
    axes[0].set_ylabel("min pairwise\ndistance (m)")
    kinds = ", ".join(w["kind"] + (" left out" if w.get("left_out") else "") for w in figures["fault_windows"])
    title = f"{case_name}: faults shaded ({kinds or 'none'})"
    if lost:
        title += "; lost: " + ", ".join(f"vessel {e['vessel']} at {e['t_s']:.2f} s" for e in lost)
    axes[0].set_title(title, fontsize=10)
    axes[1].semilogy(ts, [max(errors[t][0], 1e-4) for t in ts], color="tab:green")
    axes[1].set_ylabel("max |p_i - p_di| (m)")
    for v in vessel_ids:
        points = [(0.0, 0)]
        for m in figures["mode_timeline"]:
            if m["vessel"] == v:
                points.append((m["t_s"], MODE_LEVEL.get(m["to"], -1)))
        points.append((duration_s, points[-1][1]))
        xs, ys = [], []
        for (t0, y0), (t1, _) in zip(points, points[1:]):
            xs += [t0, t1]
            ys += [y0 + 0.06 * (v - 1), y0 + 0.06 * (v - 1)]
        axes[2].plot(xs, ys, lw=1.2, label=f"vessel {v}")
    axes[2].set_yticks(list(MODE_LEVEL.values()), list(MODE_LEVEL))
    axes[2].set_xlabel("mission time (s)")
    axes[2].legend(fontsize=7, ncol=4, loc="upper right")
    fig.tight_layout()
    path = os.path.join(run_dir, "timeline.png")
    fig.savefig(path, dpi=DPI)
    return path
