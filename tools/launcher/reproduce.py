"""`flotilla reproduce`: the offline reproduction of the paper (build/bin/flotilla-reproduce),
then its figures, metrics and checks."""

import os
import time

from launcher import child, paths
from launcher.common import EXIT_CHECKS_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, err
from launcher.options import existing_file, key_value, make_out_dir, positive_float
from launcher.results import print_summary, print_written

BINARY = paths.REPRODUCE_BINARY


def add_parser(subparsers):
    p = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's figures from a scenario (offline, no transport)",
        description="Run the offline reproduction of a scenario (build/bin/flotilla-reproduce), "
                    "then draw the paper's Figures 1-4 (+ V2 if written) into DIR and print "
                    "the metrics and their checks.",
        epilog="Exit codes: 0 all checks passed, 1 a check failed, 2 bad usage or config, "
               "130 interrupted.")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario YAML file")
    p.add_argument("--mode", required=True, choices=["continuous", "sampled"],
                   help="continuous-time law, or the sampled-data firmware law")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output directory (created if missing)")
    p.add_argument("--rate-hz", type=positive_float, metavar="F",
                   help="control rate in Hz (> 0) for the sampled-data law; passed through, "
                        "the binary's default is the scenario's")
    p.add_argument("--integrator", choices=["switching", "dopri5", "rosenbrock4"],
                   help="continuous mode: switching (default: dopri5 where the ODE is not stiff, "
                        "exponential Runge-Kutta 4 where it is), dopri5 alone, or rosenbrock4 "
                        "(tools/reproduce/README.md)")
    p.add_argument("--set", dest="overrides", action="append", default=[], type=key_value,
                   metavar="KEY=VALUE",
                   help="override a scenario value (repeatable); passed through to the binary")
    p.add_argument("--no-plots", action="store_true", help="do not draw the figures")
    p.set_defaults(func=cmd_reproduce)


def _argv(args):
    argv = [paths.find_binary(BINARY), args.scenario, "--mode", args.mode, "--out", args.out]
    if args.rate_hz is not None:
        argv += ["--rate-hz", args.rate_hz]
    if args.integrator is not None:
        argv += ["--integrator", args.integrator]
    for kv in args.overrides:
        argv += ["--set", kv]
    return argv


def _draw(out_dir):
    """The figures into out_dir; False if they could not be drawn."""
    err(f"drawing figures into {out_dir}")
    try:
        paths.load_plotter().plot_run(out_dir)
    except Exception as e:  # a broken output file must not hide the run's own result
        err(f"could not draw the figures: {e}")
        return False
    return True


def cmd_reproduce(args):
    existing_file(args.scenario)
    argv = _argv(args)
    make_out_dir(args.out)
    started = time.time() - 1.0  # mtime granularity slack for "files written"
    rc, interrupted = child.run_child(argv)
    if interrupted is not None:
        return EXIT_INTERRUPTED
    if rc < 0:
        err(f"{BINARY} was killed by signal {-rc}; no figures drawn")
        return EXIT_CHECKS_FAILED
    if rc == EXIT_USAGE:
        return EXIT_USAGE
    if rc not in (EXIT_OK, EXIT_CHECKS_FAILED):
        err(f"{BINARY} exited with unexpected code {rc}; no figures drawn")
        return EXIT_CHECKS_FAILED

    outputs_ok = args.no_plots or _draw(args.out)
    summary = print_summary(os.path.join(args.out, "metrics.json"))
    print_written(args.out, started)
    if summary is None:
        outputs_ok = False
    elif summary[0] and (summary[1] > 0) != (rc == EXIT_CHECKS_FAILED):
        err(f"note: {BINARY} exited {rc} but metrics.json reports "
            f"{summary[1]} failed check(s)")
    if rc == EXIT_OK and not outputs_ok:
        err("the run's outputs are missing or unreadable; treating the run as failed")
        return EXIT_CHECKS_FAILED
    return rc
