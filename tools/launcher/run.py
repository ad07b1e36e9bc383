"""`flotilla run`: the fleet of processes (plant, one vessel computer per vessel, gateway) started,
supervised until the gateway ends the mission, stopped; then figures, metrics, checks, processes.

cmd_run is: prepare (everything checked, nothing started, nothing written), FleetRun.execute
(start, supervise, stop, clean up), finish (figures, summary, exit code)."""

import argparse
import os
import shutil

from launcher import constants, discovery, fleet, netns, paths
from launcher.common import (EXIT_CHECKS_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, UsageError,
                             describe_end, run_err)
from launcher.options import domain_id, existing_file, key_value, make_out_dir, positive_float
from launcher.results import fresh, print_process_errors, print_processes, print_summary, print_written
from launcher.scenario import lockstep_refusal, scenario_info
from launcher.supervise import FleetRun


def add_parser(subparsers):
    p = subparsers.add_parser(
        "run",
        help="run the fleet of processes (plant, one vessel computer per vessel, gateway) "
             "over DDS on loopback",
        description="Start flotilla-plant, one flotilla-vessel per vessel of the scenario and "
                    "flotilla-gateway as separate processes, supervise them until the gateway "
                    "ends the mission, stop the rest (SIGTERM, then SIGKILL after 5 s), then "
                    "draw the figures into DIR and print the metrics, checks and processes. "
                    "Logs: DIR/logs/<role>.log; processes: DIR/processes.json.",
        epilog="Exit codes: 0 all checks passed, 1 a check failed or a process died, "
               "2 bad usage or config (nothing started), 130 interrupted.")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario YAML file")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created if missing)")
    p.add_argument("--duration", type=positive_float, metavar="S",
                   help="mission length in s (> 0): passed to every process as "
                        "--set duration_s=S (default: the scenario's)")
    p.add_argument("--clock", choices=["realtime", "lockstep"], default="realtime",
                   help="realtime: every loop on CLOCK_MONOTONIC; lockstep: the plant's tick "
                        "drives every loop (deterministic). Default realtime")
    p.add_argument("--transport", choices=["shm", "udp", "both"],
                   help="DDS transport on loopback (default: the scenario's fleet.transport)")
    p.add_argument("--domain", type=domain_id, metavar="D",
                   help=f"DDS domain id, 0..{constants.max_domain_id()} (default: the scenario's "
                        "fleet.domain_id)")
    p.add_argument("--network", choices=["loopback", "namespaces"],
                   help="loopback: every process on 127.0.0.1; namespaces: each process in its own "
                        "network namespace with its own address, UDP only, network faults applied to "
                        "the real packets by nftables (root; tools/netns/README.md). Default: the "
                        "scenario's fleet.network")
    p.add_argument("--vessels-per-host", type=int, metavar="N",
                   help="with namespaces: N vessels share each network host (the plant and the gateway "
                        "on their own). Default: the scenario's fleet.vessels_per_host (1)")
    p.add_argument("--set", dest="overrides", action="append", default=[], type=key_value,
                   metavar="KEY=VALUE",
                   help="override a scenario value (repeatable); passed to every process")
    p.add_argument("--no-plots", action="store_true", help="do not draw the figures")
    p.add_argument("--mcap", action="store_true",
                   help="also record every DDS sample the gateway takes or writes into DIR/run.mcap (MCAP, "
                        "CDR with the OMG IDL schemas, which Foxglove's readers decode)")
    p.add_argument("--view", action="store_true",
                   help="serve the live web view on http://127.0.0.1:PORT/ (the scenario's shore.view_port, 8090); "
                        "DIR/view.jsonl is written with or without it (tools/flotilla view DIR)")
    p.add_argument("--view-case", metavar="NAME", help=argparse.SUPPRESS)  # the campaign's case, for the view
    p.add_argument("--nmea", action="store_true",
                   help="send NMEA 0183 (the own ship's GGA, RMC, HDT, VTG) and AIS (every vessel's messages 1 "
                        "and 5) to chart plotters on UDP 127.0.0.1 (the scenario's shore.nmea; default port 10110)")
    p.set_defaults(func=cmd_run)


def _overrides(args):
    overrides = list(args.overrides)
    if args.duration is not None:
        overrides.append(f"duration_s={args.duration}")  # last one wins over any --set
    if getattr(args, "network", None) is not None:
        overrides.append(f"fleet.network={args.network}")
    if getattr(args, "vessels_per_host", None) is not None:
        overrides.append(f"fleet.vessels_per_host={args.vessels_per_host}")
    return overrides


def _fleet_settings(args, info):
    """The clock refusal, then the domain and transport (the scenario's unless given)."""
    refusal = lockstep_refusal(info) if args.clock == "lockstep" else None
    if refusal:
        raise UsageError(f"{args.scenario}: {refusal}; nothing started")
    if args.domain is None:
        args.domain = int(info["domain_id"])
    if args.transport is None:
        args.transport = str(info["transport"])
    if info.get("discovery") == "server" and args.transport == "shm":
        raise UsageError("--transport shm: the discovery servers are reached over UDP; allowed with "
                         "fleet.discovery server: udp or both; nothing started")
    if info.get("network") == "namespaces":
        if args.transport == "shm":
            raise UsageError("--transport shm: shared memory would bypass the network namespaces; "
                             "allowed with fleet.network namespaces: udp (both means udp there); nothing started")
        args.transport = "udp"


def _make_run_dirs(out_dir):
    make_out_dir(out_dir)
    try:
        os.makedirs(os.path.join(out_dir, "logs"), exist_ok=True)
    except OSError as e:
        raise UsageError(f"cannot create {os.path.join(out_dir, 'logs')}: {e.strerror}") from None
    # A checkpoint or a status record left by an earlier run in DIR must not seed this one.
    for folder in ("checkpoints", "records", fleet.FAULT_RECORD_DIR):
        shutil.rmtree(os.path.join(out_dir, folder), ignore_errors=True)
        os.makedirs(os.path.join(out_dir, folder), exist_ok=True)
    try:
        os.remove(os.path.join(out_dir, fleet.STATUS_FILE))
    except FileNotFoundError:
        pass


def prepare(args):
    """Everything checked before anything starts (a UsageError: nothing started, nothing written
    into DIR), then DIR made: (info, children, network)."""
    existing_file(args.scenario)
    overrides = _overrides(args)
    info = scenario_info(args.scenario, overrides)
    _fleet_settings(args, info)
    timing_dir = getattr(args, "timing_dir", None)  # set by `flotilla timing`
    children = fleet.fleet_children(args, info, overrides, args.out, timing_dir)
    network = netns.fleet_network(info, args.domain, children)
    _make_run_dirs(args.out)
    discovery.write_profiles(info, args.domain, args.out)
    fleet.load_libc()
    return info, children, network


def cmd_run(args):
    info, children, network = prepare(args)
    if getattr(args, "view", False):  # `flotilla timing` runs this without the option
        print(f"view: http://127.0.0.1:{info['view_port']}/", flush=True)
    run = FleetRun(args, info, children, network)
    run.execute()
    return finish(args, run)


def _gateway_exit_code(run):
    """The run's exit code from its outcome and the gateway's end; None: return EXIT_USAGE now."""
    gateway, grc = run.gateway, run.gateway.returncode
    if run.outcome in ("timeout", "network-failed"):
        return EXIT_CHECKS_FAILED
    if grc == EXIT_USAGE:
        run_err(f"{paths.GATEWAY_BINARY} refused its command line or the scenario (exit 2); "
                f"see {gateway.log}")
        return None
    if grc in (EXIT_OK, EXIT_CHECKS_FAILED):
        return grc
    run_err(f"gateway (pid {gateway.pid}) {describe_end(grc)}; see {gateway.log}")
    return EXIT_CHECKS_FAILED


def _draw_figures(args, run):
    """The figures, when the gateway ended the mission; False if they could not be drawn."""
    if args.no_plots or run.outcome != "gateway":
        return True
    trajectory = os.path.join(args.out, "trajectory.csv")
    if not fresh(trajectory, run.run_started):
        run_err(f"{trajectory} was not written by this run; no figures drawn")
        return False
    run_err(f"drawing figures into {args.out}")
    try:
        paths.load_plotter().plot_run(args.out)
    except Exception as e:  # a broken output file must not hide the run's own result
        run_err(f"could not draw the figures: {e}")
        return False
    return True


def _summary(args, run):
    """Metrics, checks, processes and the files written; (n_checks, n_failed) or None."""
    metrics = os.path.join(args.out, "metrics.json")
    if fresh(metrics, run.run_started):
        summary = print_summary(metrics)
    else:
        run_err(f"{metrics} was not written by this run")
        summary = None
    print_processes(run.children)
    print_written(args.out, run.run_started)
    if os.path.isfile(os.path.join(args.out, "view.jsonl")):
        print(f"\nThe run in the web view, with a time slider: tools/flotilla view {args.out}")
    print_process_errors(run.children)
    return summary


def finish(args, run):
    """After the fleet stopped: figures, the summary, and the exit code of `run`."""
    if run.outcome in ("interrupted", "start-failed"):
        print_processes(run.children)
        return EXIT_INTERRUPTED if run.outcome == "interrupted" else EXIT_CHECKS_FAILED
    any_died = any(c.died for c in run.fleet)
    rc = _gateway_exit_code(run)
    if rc is None:
        print_processes(run.children)
        return EXIT_USAGE
    grc = run.gateway.returncode
    outputs_ok = _draw_figures(args, run)
    summary = _summary(args, run)
    if summary is None:
        outputs_ok = False
    elif summary[0] and grc in (EXIT_OK, EXIT_CHECKS_FAILED) and \
            (summary[1] > 0) != (grc == EXIT_CHECKS_FAILED):
        run_err(f"note: {paths.GATEWAY_BINARY} exited {grc} but metrics.json reports "
                f"{summary[1]} failed check(s)")
    if any_died:
        run_err("a process of the fleet died; the run is failed")
        rc = EXIT_CHECKS_FAILED
    if run.network_left:
        rc = EXIT_CHECKS_FAILED
    if rc == EXIT_OK and not outputs_ok:
        run_err("the run's outputs are missing or unreadable; treating the run as failed")
        rc = EXIT_CHECKS_FAILED
    return rc
