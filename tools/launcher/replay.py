"""`flotilla replay RUN_DIR --vessel I [--target host|cortex-m7] [--out DIR]`: re-runs a vessel's
executive on what it recorded (RUN_DIR/records/vessel-I.flrc, then vessel-I.restart<n>.flrc for
each restart) and compares every output bit for bit (build/bin/flotilla-replay). cortex-m7: the
executive runs in QEMU on the Cortex-M7 build (port/cortex-m7), and its outputs are compared.
Writes DIR/replay.json (default RUN_DIR); exit 0 only when every tick matched."""

import glob
import os
import re
import subprocess

from launcher import paths
from launcher.common import EXIT_CHECKS_FAILED, EXIT_OK, UsageError, err

REPLAY_BINARY = "flotilla-replay"
PORT_DIR = os.path.join(paths.REPO_ROOT, "port", "cortex-m7")
BUILD_AND_RUN = os.path.join(PORT_DIR, "build_and_run.sh")


def add_parser(subparsers):
    p = subparsers.add_parser(
        "replay", help="replay a vessel's tick record bit for bit (host or Cortex-M7 in QEMU)",
        description="Re-run a vessel's executive on the inputs it recorded during a run and compare "
                    "every output (tau, mode and reasons, Theta_hat) bit for bit with what it gave out.",
        epilog="Exit codes: 0 every tick matched, 1 a tick differed or a record is incomplete, "
               "2 bad usage or no record.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run folder of tools/flotilla run")
    p.add_argument("--vessel", type=int, required=True, metavar="I", help="vessel id")
    p.add_argument("--target", choices=["host", "cortex-m7"], default="host",
                   help="host (default), or the Cortex-M7 build in QEMU")
    p.add_argument("--out", metavar="DIR", help="where replay.json goes (default RUN_DIR)")
    p.set_defaults(func=cmd_replay)


def vessel_records(run_dir, vessel):
    """The vessel's records in the order of its lives: vessel-I.flrc, vessel-I.restart1.flrc, ..."""
    first = os.path.join(run_dir, "records", f"vessel-{vessel}.flrc")
    restarts = glob.glob(os.path.join(run_dir, "records", f"vessel-{vessel}.restart*.flrc"))
    number = lambda p: int(re.search(r"\.restart(\d+)\.flrc$", p).group(1))  # noqa: E731
    found = ([first] if os.path.isfile(first) else []) + sorted(restarts, key=number)
    if not found:
        raise UsageError(f"no tick record of vessel {vessel} in {os.path.join(run_dir, 'records')} "
                         "(was firmware.record_ticks false?)")
    return found


def run_on_cortex_m7(records, out_dir):
    """Each record replayed in QEMU; the outputs streams, in order."""
    outputs = []
    for k, record in enumerate(records):
        out = os.path.join(out_dir, "cortex-m7", os.path.basename(record).replace(".flrc", ".outputs.flrc"))
        argv = ["bash", BUILD_AND_RUN, record, out] + ([] if k == 0 else ["--no-build"])
        print(f"flotilla replay: {os.path.basename(record)} on the Cortex-M7 build in QEMU", flush=True)
        r = subprocess.run(argv, capture_output=True, text=True)
        if r.returncode > 3 or not os.path.isfile(out):
            raise UsageError(f"the Cortex-M7 replay of {record} failed (exit {r.returncode}):\n"
                             f"{(r.stdout + r.stderr)[-3000:]}")
        outputs.append(out)
    return outputs


def cmd_replay(args):
    if not os.path.isdir(args.run_dir):
        raise UsageError(f"{args.run_dir} is not a folder")
    out_dir = args.out or args.run_dir
    os.makedirs(out_dir, exist_ok=True)
    records = vessel_records(args.run_dir, args.vessel)
    argv = [paths.find_binary(REPLAY_BINARY), "--vessel", str(args.vessel), "--target", args.target,
            "--out", os.path.join(out_dir, "replay.json")] + records
    if args.target == "cortex-m7":
        argv += ["--outputs"] + run_on_cortex_m7(records, out_dir)
    r = subprocess.run(argv, capture_output=True, text=True)
    print(r.stdout, end="", flush=True)
    if r.stderr:
        err(r.stderr.strip())
    if r.returncode not in (0, 1):
        raise UsageError(f"{REPLAY_BINARY} exited with code {r.returncode}")
    print(f"flotilla replay: {os.path.join(out_dir, 'replay.json')}")
    return EXIT_OK if r.returncode == 0 else EXIT_CHECKS_FAILED
