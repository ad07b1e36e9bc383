"""The command line of tools/flotilla: the parser, the subcommand table and main().

Each subcommand is a module with add_parser(subparsers), which declares its options and sets
func, and a cmd_<name>(args) that runs it and returns the exit code. SUBCOMMANDS lists them in
the order `flotilla --help` shows them.
"""

import argparse

from launcher import discovery_report, faults, port_report, replay, reproduce, run, timing, view
from launcher.common import EXIT_INTERRUPTED, EXIT_USAGE, UsageError, err

SUBCOMMANDS = [
    reproduce,
    run,
    timing,
    faults,
    replay,
    port_report,
    discovery_report,
    view,
]


def build_parser():
    parser = argparse.ArgumentParser(
        prog="flotilla",
        description="Flotilla: simulator of marine autopilot firmware (formation control of "
                    "CyberShip II vessels, Ghommam, Saad & Mnif, ICRA 2010).",
        epilog="Binaries are taken from $FLOTILLA_BIN_DIR, else <repo>/build/bin. "
               "Exit codes: 0 ok, 1 the run failed its checks, 2 bad usage or config, "
               "130 interrupted. See tools/README.md.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    sub.required = True
    for module in SUBCOMMANDS:
        module.add_parser(sub)
    return parser


def main(argv=None, run_child=None):
    """Parse argv (sys.argv[1:] if None) and run the subcommand; its exit code. run_child, if
    given, replaces launcher.child.run_child for the runs `faults` starts (a test's stub)."""
    try:
        parser = build_parser()
    except UsageError as e:  # the parser's help needs the fleet constants
        err(str(e))
        return EXIT_USAGE
    args = parser.parse_args(argv)  # usage errors exit 2 here
    if run_child is not None:
        args.run_child = run_child
    try:
        return args.func(args)
    except UsageError as e:
        err(str(e))
        return EXIT_USAGE
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
