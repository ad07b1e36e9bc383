#!/usr/bin/python3
"""Redraw Figures 1-4 of Ghommam, Saad & Mnif (ICRA 2010) from one Flotilla run directory.

Module use:   from plot_run import plot_run; paths = plot_run("out/run1")
Script use:   /usr/bin/python3 tools/plots/plot_run.py RUN_DIR [--out OUT_DIR]

Reads RUN_DIR/trajectory.csv (and RUN_DIR/lyapunov.csv if present) and writes
  fig1_paths.png, fig2_vessel1_errors.png, fig3_velocity_norms.png,
  fig4_distances_from_vessel1.png [, fig5_lyapunov.png]
Only the standard library, numpy and matplotlib (Agg, no pyplot) are used.
"""

import argparse
import math
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402  (after the backend choice)
from matplotlib.lines import Line2D  # noqa: E402

TRAJECTORY_COLUMNS = (
    "t_s", "vessel", "x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps",
    "x_d_m", "y_d_m", "psi_d_rad", "tau_x_n", "tau_y_n", "tau_n_nm",
)
LYAPUNOV_COLUMNS = ("t_s", "v2")
DPI = 110
MAX_VESSELS = 64  # kMaxVessels (common/fleet_capacity.hpp)


class PlotInputError(Exception):
    """A run directory whose files cannot be plotted (missing, empty, malformed)."""


# ----------------------------------------------------------------------------------- loading

def _read_csv(path, required):
    """Return {column: float array} for the required columns of a CSV with a header row.

    Columns are found by name, so extra columns are tolerated; missing ones are an error.
    """
    if not os.path.isfile(path):
        raise PlotInputError(f"{path} not found")
    with open(path, "r", encoding="utf-8-sig", newline="") as f:
        header_line = f.readline()
    header = [h.strip() for h in header_line.strip().split(",")]
    missing = [c for c in required if c not in header]
    if missing:
        raise PlotInputError(
            f"{path}: header is missing column(s) {', '.join(missing)}\n"
            f"  expected: {','.join(required)}\n"
            f"  got:      {header_line.strip()}")
    try:
        with open(path, "r", encoding="utf-8-sig", newline="") as f:
            f.readline()
            body = [ln for ln in f if ln.strip()]
        if not body:
            raise PlotInputError(f"{path}: no data rows")
        data = np.loadtxt(body, delimiter=",", ndmin=2, dtype=float)
    except ValueError as e:
        raise PlotInputError(f"{path}: cannot parse: {e}") from None
    if data.shape[1] != len(header):
        raise PlotInputError(
            f"{path}: {data.shape[1]} values per row but {len(header)} header columns")
    return {c: data[:, header.index(c)] for c in required}


class Vessel:
    """One vessel's rows of trajectory.csv, sorted by time."""

    def __init__(self, vid, cols, mask):
        order = np.argsort(cols["t_s"][mask], kind="stable")
        self.id = vid
        for name in TRAJECTORY_COLUMNS:
            if name != "vessel":
                setattr(self, name, cols[name][mask][order])

    def position_at(self, t):
        """(x, y) linearly interpolated at time t, or None if t is outside this vessel's data."""
        if len(self.t_s) == 0 or t < self.t_s[0] - 1e-9 or t > self.t_s[-1] + 1e-9:
            return None
        return float(np.interp(t, self.t_s, self.x_m)), float(np.interp(t, self.t_s, self.y_m))


def load_trajectory(path):
    cols = _read_csv(path, TRAJECTORY_COLUMNS)
    ids_f = cols["vessel"]
    if not np.all(np.isfinite(ids_f)) or np.any(ids_f != np.round(ids_f)):
        raise PlotInputError(f"{path}: the vessel column must hold integer ids")
    ids = sorted(set(int(i) for i in ids_f))
    if len(ids) > MAX_VESSELS:
        raise PlotInputError(f"{path}: {len(ids)} vessels; at most {MAX_VESSELS} are supported")
    return [Vessel(i, cols, ids_f == i) for i in ids]


def wrap_angle(a):
    """Wrap to (-pi, pi]."""
    return math.pi - np.mod(math.pi - np.asarray(a, dtype=float), 2.0 * math.pi)


# ----------------------------------------------------------------------------------- helpers

def _colors(n):
    if n > 20:  # beyond the qualitative maps: evenly along a continuous one
        cmap = matplotlib.colormaps["turbo"]
        return [cmap(i / (n - 1)) for i in range(n)]
    cmap = matplotlib.colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def _new_figure(w=9.0, h=6.0):
    return Figure(figsize=(w, h), dpi=DPI, layout="constrained")


def _save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)
    written.append(path)


def _snapshot_step(duration):
    """A round time step giving about 4-7 formation snapshots over the run."""
    if duration <= 0:
        return None
    for exp in range(-2, 7):
        for base in (1, 2, 5):
            step = base * 10.0 ** exp
            if duration / step <= 6.5:
                return step
    return duration


def _legend_kwargs(n_entries):
    ncol = 1 if n_entries <= 8 else 2 if n_entries <= 20 else 4
    return dict(fontsize="small" if n_entries <= 8 else "x-small" if n_entries <= 20 else "xx-small", ncol=ncol)


# ----------------------------------------------------------------------------------- figures

def fig1_paths(vessels, colors):
    fig = _new_figure(10.0, 7.0)
    ax = fig.add_subplot(1, 1, 1)
    t0 = min(float(v.t_s[0]) for v in vessels)
    t1 = max(float(v.t_s[-1]) for v in vessels)

    step = _snapshot_step(t1 - t0)
    snapshots = []
    if len(vessels) >= 2 and step:
        k = math.ceil(t0 / step - 1e-9)
        while k * step <= t1 + 1e-9:
            snapshots.append(k * step)
            k += 1
    for i, ts in enumerate(snapshots):
        pts = [v.position_at(ts) for v in vessels]
        pts = [p for p in pts if p is not None]
        if len(pts) < 2:
            continue
        xs = [p[0] for p in pts] + [pts[0][0]]
        ys = [p[1] for p in pts] + [pts[0][1]]
        shade = 0.75 - 0.55 * (i / max(1, len(snapshots) - 1))  # later = darker
        ax.plot(xs, ys, color=str(shade), lw=1.0, zorder=1)
        top = max(pts, key=lambda p: p[1])
        ax.annotate(f"t={ts:g} s", top, xytext=(0, 5), textcoords="offset points",
                    ha="center", fontsize="x-small", color=str(shade * 0.8))

    for v, c in zip(vessels, colors):
        ax.plot(v.x_d_m, v.y_d_m, ls="--", lw=0.8, color=c, alpha=0.9, zorder=2)
        ax.plot(v.x_m, v.y_m, ls="-", lw=1.6, color=c, label=f"vessel {v.id}", zorder=3)
        ax.plot(v.x_m[0], v.y_m[0], marker="o", ms=6, mfc="white", mec=c, mew=1.5, zorder=4)

    handles, labels = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], color="k", lw=1.6, label="actual path"),
        Line2D([], [], color="k", lw=0.8, ls="--", label="desired path"),
        Line2D([], [], color="k", ls="", marker="o", mfc="white", label="start"),
    ]
    if snapshots and len(vessels) >= 2:
        handles.append(Line2D([], [], color="0.45", lw=1.0,
                              label=f"formation every {snapshots[1] - snapshots[0]:g} s"
                              if len(snapshots) > 1 else "formation"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              **_legend_kwargs(len(handles)))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Fig. 1 - paths of {len(vessels)} vessel(s) (solid) and desired paths (dashed)")
    ax.grid(True, alpha=0.3)
    return fig


def fig2_errors(vessels):
    v = next((w for w in vessels if w.id == 1), vessels[0])
    fig = _new_figure(9.0, 7.5)
    axes = fig.subplots(3, 1, sharex=True)
    series = [
        (v.x_m - v.x_d_m, f"x{v.id} - x_d{v.id} [m]"),
        (v.y_m - v.y_d_m, f"y{v.id} - y_d{v.id} [m]"),
        (wrap_angle(v.psi_rad - v.psi_d_rad), f"psi{v.id} - psi_d{v.id} [rad]"),
    ]
    for ax, (e, label) in zip(axes, series):
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.plot(v.t_s, e, color="C0", lw=1.4)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        final = float(e[-1])
        ax.annotate(f"final {final:.3g}", xy=(1.0, 1.0), xycoords="axes fraction",
                    xytext=(-4, -4), textcoords="offset points", ha="right", va="top",
                    fontsize="small", color="0.3")
    axes[2].set_ylim(min(-0.1, axes[2].get_ylim()[0]), max(0.1, axes[2].get_ylim()[1]))
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"Fig. 2 - tracking errors of vessel {v.id} "
                 "(heading error wrapped to (-pi, pi])")
    return fig


def fig3_velocity_norms(vessels, colors):
    fig = _new_figure(9.0, 5.5)
    ax = fig.add_subplot(1, 1, 1)
    norms = []
    for v, c in zip(vessels, colors):
        n = np.sqrt(v.u_mps ** 2 + v.v_mps ** 2 + v.r_radps ** 2)
        norms.append((v, n))
        ax.plot(v.t_s, n, color=c, lw=1.3, label=f"|nu_{v.id}|")
    allv = np.concatenate([n for _, n in norms])
    allv = allv[np.isfinite(allv)]
    title = "Fig. 3 - velocity norms |nu_i| = sqrt(u^2 + v^2 + r^2)"
    if allv.size:
        peak = float(allv.max())
        p99 = float(np.percentile(allv, 99))
        top = 1.1 * p99 if p99 > 0 else peak
        if peak > top * 1.0001 and top > 0:
            t_clip = max(float(v.t_s[n > top].max()) for v, n in norms if np.any(n > top))
            ax.set_ylim(0.0, top)
            title += (f"\n(view clipped at 1.1 x 99th percentile; peak {peak:.3g} "
                      f"off-scale until t = {t_clip:.3g} s)")
        else:
            ax.set_ylim(0.0, 1.05 * peak if peak > 0 else 1.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|nu_i|  [m/s, rad/s mixed]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if len(vessels) <= 8:
        ax.legend(loc="upper right", **_legend_kwargs(len(vessels)))
    else:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), **_legend_kwargs(len(vessels)))
    return fig


def fig4_distances(vessels, colors):
    fig = _new_figure(10.0, 5.5)
    ax = fig.add_subplot(1, 1, 1)
    ref = next((w for w in vessels if w.id == 1), vessels[0])
    others = [(v, c) for v, c in zip(vessels, colors) if v is not ref]
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"|p_{ref.id} - p_j| [m]")
    ax.set_title(f"Fig. 4 - distances from vessel {ref.id} (dashed: final values)")
    ax.grid(True, alpha=0.3)
    if not others:
        ax.text(0.5, 0.5, "only one vessel: no inter-vessel distances", ha="center",
                va="center", transform=ax.transAxes, fontsize="large", color="0.4")
        return fig
    finals = []
    for v, c in others:
        t = ref.t_s[(ref.t_s >= v.t_s[0] - 1e-9) & (ref.t_s <= v.t_s[-1] + 1e-9)]
        xj = np.interp(t, v.t_s, v.x_m)
        yj = np.interp(t, v.t_s, v.y_m)
        d = np.hypot(np.interp(t, ref.t_s, ref.x_m) - xj, np.interp(t, ref.t_s, ref.y_m) - yj)
        if d.size == 0:
            continue
        ax.plot(t, d, color=c, lw=1.4, label=f"|p_{ref.id} - p_{v.id}|  (final {d[-1]:.3g} m)")
        ax.axhline(float(d[-1]), color=c, ls="--", lw=0.8, alpha=0.8)
        finals.append((float(d[-1]), v.id, c))
    # Label the final-value lines in the right margin, spread apart so they do not overlap;
    # with many vessels the legend (which holds the final values too) is the readable key.
    if 0 < len(finals) <= 8:
        lo, hi = ax.get_ylim()
        gap = 0.045 * (hi - lo)
        finals.sort()
        ys = []
        for val, _, _ in finals:
            ys.append(max(val, ys[-1] + gap) if ys else val)
        overflow = ys[-1] - (hi - 0.5 * gap)
        if overflow > 0:
            ys = [y - overflow for y in ys]
        for (val, vid, c), y in zip(finals, ys):
            ax.annotate(f"{vid}: {val:.3g} m", xy=(1.0, val), xycoords=("axes fraction", "data"),
                        xytext=(1.01, y), textcoords=("axes fraction", "data"),
                        va="center", fontsize="x-small", color=c, annotation_clip=False,
                        arrowprops=dict(arrowstyle="-", color=c, lw=0.5)
                        if abs(y - val) > 0.2 * gap else None)
    if len(finals) <= 8:
        ax.legend(loc="upper left", bbox_to_anchor=(1.09, 1.0), **_legend_kwargs(len(finals)))
    else:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=4, fontsize="x-small")
    return fig


def fig5_lyapunov(path):
    cols = _read_csv(path, LYAPUNOV_COLUMNS)
    order = np.argsort(cols["t_s"], kind="stable")
    t, v2 = cols["t_s"][order], cols["v2"][order]
    fig = _new_figure(9.0, 5.0)
    ax = fig.add_subplot(1, 1, 1)
    positive = np.isfinite(v2) & (v2 > 0)
    title = "Fig. 5 - Lyapunov function V2 (log scale)"
    if np.any(positive):
        ax.semilogy(t[positive], v2[positive], color="C3", lw=1.4, label="V2")
        ax.legend(loc="upper right", fontsize="small")
        if not np.all(positive):
            title += f"\n({int((~positive).sum())} non-positive sample(s) not shown)"
    else:
        ax.text(0.5, 0.5, "no positive V2 samples to draw on a log scale", ha="center",
                va="center", transform=ax.transAxes, color="0.4")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("V2 [-]")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    return fig


# ----------------------------------------------------------------------------------- entry

def plot_run(run_dir, out_dir=None):
    """Draw the figures of one run; return the list of PNG paths written.

    Raises PlotInputError if trajectory.csv (or an existing lyapunov.csv) is unusable.
    """
    out_dir = out_dir or run_dir
    vessels = load_trajectory(os.path.join(run_dir, "trajectory.csv"))
    os.makedirs(out_dir, exist_ok=True)
    colors = _colors(len(vessels))
    written = []
    _save(fig1_paths(vessels, colors), out_dir, "fig1_paths.png", written)
    _save(fig2_errors(vessels), out_dir, "fig2_vessel1_errors.png", written)
    _save(fig3_velocity_norms(vessels, colors), out_dir, "fig3_velocity_norms.png", written)
    _save(fig4_distances(vessels, colors), out_dir, "fig4_distances_from_vessel1.png", written)
    lyap = os.path.join(run_dir, "lyapunov.csv")
    if os.path.exists(lyap):
        _save(fig5_lyapunov(lyap), out_dir, "fig5_lyapunov.png", written)
    return written


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="plot_run.py",
        description="Redraw the paper's Figures 1-4 (and V2, if lyapunov.csv exists) "
                    "from a Flotilla run directory.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="directory holding trajectory.csv")
    p.add_argument("--out", metavar="DIR", help="where to write the PNGs (default: RUN_DIR)")
    args = p.parse_args(argv)
    try:
        paths = plot_run(args.run_dir, args.out)
    except PlotInputError as e:
        print(f"plot_run.py: {e}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
