"""`flotilla discovery-report`: simple discovery against the fleet's discovery servers
(fleet.discovery: simple | server), measured side by side on the same machine, one run per row.

Each run is a `flotilla run` of configs/fleet<N>.yaml in lockstep with security off (Fast DDS
2.9.1's discovery server has no DDS Security), alone in a network namespace made for it and removed
after (its own loopback, so that nftables counts this run's packets only). In that namespace an
nftables counter on the output hook counts the UDP packets and bytes sent to the domain's discovery
ports: every participant's metatraffic port and the servers'. Discovery (participant and endpoint
announcements) and liveliness travel there; the fleet's data goes over shared memory (transport
both). The counters are read at the mission's start (the gateway's status channel) and at the end.

Written into DIR: discovery.csv, discovery.json, discovery.png, and each run's folder
(N<n>-<mode>/)."""

import csv
import json
import os
import subprocess
import sys
import time

from launcher import constants, paths
from launcher.common import EXIT_CHECKS_FAILED, EXIT_OK, UsageError, read_json, run_err, write_json
from launcher.fleet_constants import discovery_port, discovery_server_port
from launcher.gateway_status import StatusTail
from launcher.options import domain_id, make_out_dir, positive_float

MODES = ("simple", "server")
POLL_S = 0.2
TABLE = "flotilla_discovery"
FIELDS = ["vessels", "discovery", "exit_code", "mission_start_after_s", "launch_to_mission_s",
          "packets_to_start", "kib_to_start", "packets_per_s_in_mission", "kib_per_s_in_mission",
          "processes_cpu_s", "mission_wall_s"]


def add_parser(subparsers):
    p = subparsers.add_parser(
        "discovery-report",
        help="simple discovery against the discovery servers: start-up time and discovery traffic "
             "at several fleet sizes (root: a network namespace per run)",
        description=__doc__.split("\n\n")[1].replace("\n", " "))
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--sizes", default="16,32,64", help="fleet sizes, configs/fleet<N>.yaml each (default 16,32,64)")
    p.add_argument("--duration", type=positive_float, default=1.0, metavar="S",
                   help="simulated mission length of each run (default 1 s)")
    p.add_argument("--startup-timeout", type=positive_float, default=180.0, metavar="S",
                   help="fleet.startup_timeout_s of each run (default 180 s: simple discovery of 64 vessels "
                        "takes longer than the configs' 60 s on a loaded 2-core machine)")
    p.add_argument("--domain", type=domain_id, default=175, metavar="D", help="DDS domain id (default 175)")
    p.add_argument("--no-plots", action="store_true", help="do not draw discovery.png")
    p.set_defaults(func=cmd_discovery_report)


def _sizes(text):
    try:
        sizes = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise UsageError(f"--sizes {text!r}: a comma-separated list of fleet sizes") from None
    for n in sizes:
        if not os.path.exists(_config(n)):
            raise UsageError(f"--sizes: {_config(n)} does not exist; nothing started")
    return sizes


def _config(n):
    return os.path.join(paths.REPO_ROOT, "configs", f"fleet{n}.yaml")


def _ports(domain):
    c = constants.constants()
    ports = [discovery_port(c, domain, pid) for pid in range(int(c["max_participants"]))]
    ports += [discovery_server_port(c, domain, k) for k in range(int(c["discovery_server_count"]))]
    return ports


def _run(argv, **kw):
    return subprocess.run(argv, capture_output=True, text=True, check=False, **kw)


class CountedNamespace:
    """A network namespace with lo up and the discovery-port counter; removed by close()."""

    def __init__(self, name, ports):
        self.name = name
        r = _run(["ip", "netns", "add", name])
        if r.returncode != 0:
            raise UsageError(f"cannot make network namespace {name} (root, iproute2): {r.stderr.strip()}")
        ruleset = (f"table inet {TABLE} {{\n  counter discovery {{ }}\n  chain output {{\n"
                   f"    type filter hook output priority 0; policy accept;\n"
                   f"    udp dport {{ {', '.join(str(p) for p in ports)} }} counter name discovery\n  }}\n}}\n")
        for argv, stdin in ((["ip", "-n", name, "link", "set", "lo", "up"], None),
                            (self.prefix() + ["nft", "-f", "-"], ruleset)):
            r = _run(argv, input=stdin)
            if r.returncode != 0:
                self.close()
                raise UsageError(f"{' '.join(argv)}: {r.stderr.strip()}")

    def prefix(self):
        return ["ip", "netns", "exec", self.name]

    def counter(self):
        """(packets, bytes) counted so far."""
        r = _run(self.prefix() + ["nft", "-j", "list", "counter", "inet", TABLE, "discovery"])
        for item in json.loads(r.stdout or "{}").get("nftables", []):
            if "counter" in item:
                return int(item["counter"]["packets"]), int(item["counter"]["bytes"])
        raise RuntimeError(f"no counter in namespace {self.name}: {r.stderr.strip()}")

    def close(self):
        _run(["ip", "netns", "del", self.name])


def _one_run(args, n, mode, out_dir):
    """One row: the run in its counted namespace."""
    run_dir = os.path.join(out_dir, f"N{n}-{mode}")
    argv = [sys.executable, paths.FLOTILLA_SCRIPT, "run", _config(n), "--out", run_dir,
            "--clock", "lockstep", "--duration", f"{float(args.duration):g}", "--no-plots", "--domain", str(args.domain),
            "--set", "fleet.security=off", "--set", f"fleet.discovery={mode}",
            "--set", f"fleet.startup_timeout_s={float(args.startup_timeout):g}"]
    ns = CountedNamespace(f"fltdisc{os.getpid()}", _ports(args.domain))
    try:
        os.makedirs(run_dir, exist_ok=True)
        status = StatusTail(os.path.join(run_dir, "gateway_status.jsonl"))
        launched = time.monotonic()
        with open(os.path.join(run_dir, "discovery_report_run.log"), "w") as log:
            child = subprocess.Popen(ns.prefix() + argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
            at_start = mission_start = None
            while child.poll() is None:
                time.sleep(POLL_S)
                for record in status.read():
                    if mission_start is None and record.get("state") == "running":  # no mission time: no truth yet
                        mission_start = float(record["t_monotonic_s"]) - float(record.get("mission_time_s") or 0.0)
                        at_start = ns.counter()
            ended = time.monotonic()
            total = ns.counter()
    finally:
        ns.close()
    return _row(n, mode, child.returncode, run_dir, launched, mission_start, ended, at_start, total)


def _row(n, mode, rc, run_dir, launched, mission_start, ended, at_start, total):
    metrics = read_json(os.path.join(run_dir, "metrics.json")) or {}
    processes = read_json(os.path.join(run_dir, "processes.json")) or []
    row = {"vessels": n, "discovery": mode, "exit_code": rc,
           "mission_start_after_s": metrics.get("mission_start_after_s"),
           "processes_cpu_s": round(sum(p.get("cpu_s") or 0.0 for p in processes), 2)}
    if mission_start is not None and at_start is not None:
        mission_s = max(ended - mission_start, 1e-9)
        row.update({"launch_to_mission_s": round(mission_start - launched, 2),
                    "packets_to_start": at_start[0], "kib_to_start": round(at_start[1] / 1024.0, 1),
                    "packets_per_s_in_mission": round((total[0] - at_start[0]) / mission_s, 1),
                    "kib_per_s_in_mission": round((total[1] - at_start[1]) / 1024.0 / mission_s, 1),
                    "mission_wall_s": round(mission_s, 2)})
    return row


def _write(out_dir, rows):
    write_json(os.path.join(out_dir, "discovery.json"), {"rows": rows, "note": __doc__.split("\n\n")[1]})
    with open(os.path.join(out_dir, "discovery.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)


def _plot(out_dir, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for key, ax, title in (("launch_to_mission_s", axes[0], "launch to mission start (s)"),
                           ("packets_to_start", axes[1], "discovery packets before the mission"),
                           ("packets_per_s_in_mission", axes[2], "discovery packets per s in the mission")):
        for mode in MODES:
            pts = [(r["vessels"], r[key]) for r in rows if r["discovery"] == mode and r.get(key) is not None]
            if pts:
                ax.plot(*zip(*pts), marker="o", label=mode)
        ax.set_title(title)
        ax.set_xlabel("vessels")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "discovery.png"), dpi=110)
    plt.close(fig)


def cmd_discovery_report(args):
    sizes = _sizes(args.sizes)
    make_out_dir(args.out)
    rows = []
    for n in sizes:
        for mode in MODES:
            print(f"flotilla discovery-report: {n} vessels, discovery {mode}", flush=True)
            rows.append(_one_run(args, n, mode, args.out))
            print("  " + ", ".join(f"{k} {rows[-1].get(k)}" for k in FIELDS[2:]), flush=True)
            _write(args.out, rows)
    if not args.no_plots:
        _plot(args.out, rows)
    print(f"wrote {os.path.join(args.out, 'discovery.csv')}, discovery.json"
          f"{'' if args.no_plots else ', discovery.png'}")
    failed = [f"{r['vessels']} {r['discovery']}" for r in rows if r["exit_code"] != EXIT_OK]
    if failed:
        run_err(f"runs failed: {', '.join(failed)} (see their folders)")
        return EXIT_CHECKS_FAILED
    return EXIT_OK
