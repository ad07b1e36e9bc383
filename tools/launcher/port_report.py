"""`flotilla port-report --out DIR [--record FILE]`: the footprint of the control core on the
Cortex-M7 (port/cortex-m7/README.md): builds the bare-metal replay, runs it in QEMU on a vessel's
tick record and writes DIR/footprint.json (flash, RAM, heap 0, the step's worst-case stack, the
step's instruction count in QEMU), printed as a table. Without --record, the record is vessel 1's
from a 30 s lockstep run of configs/paper.yaml (in DIR/fleet)."""

import os
import subprocess

from launcher import paths
from launcher.common import EXIT_CHECKS_FAILED, EXIT_OK, UsageError
from launcher.replay import BUILD_AND_RUN

PAPER = os.path.join(paths.REPO_ROOT, "configs", "paper.yaml")


def add_parser(subparsers):
    p = subparsers.add_parser(
        "port-report", help="flash, RAM, stack and instructions per step of the Cortex-M7 build",
        description="Build the control core for a bare-metal Cortex-M7, replay a vessel's record in QEMU "
                    "and write DIR/footprint.json.",
        epilog="Exit codes: 0 written and the replay bit-equal, 1 written but the replay differed, "
               "2 bad usage or a build/QEMU failure.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--record", metavar="FILE", help="a tick record (default: a 30 s lockstep paper run's vessel 1)")
    p.set_defaults(func=cmd_port_report)


def lockstep_record(out_dir):
    fleet_dir = os.path.join(out_dir, "fleet")
    print(f"flotilla port-report: a 30 s lockstep run of {PAPER} for vessel 1's record", flush=True)
    r = subprocess.run([paths.FLOTILLA_SCRIPT, "run", PAPER, "--out", fleet_dir, "--clock", "lockstep",
                        "--duration", "30", "--no-plots", "--domain", "61"], capture_output=True, text=True)
    record = os.path.join(fleet_dir, "records", "vessel-1.flrc")
    if r.returncode != 0 or not os.path.isfile(record):
        raise UsageError(f"the lockstep run failed (exit {r.returncode}):\n{(r.stdout + r.stderr)[-3000:]}")
    return record


def cmd_port_report(args):
    os.makedirs(args.out, exist_ok=True)
    record = os.path.abspath(args.record) if args.record else lockstep_record(args.out)
    if not os.path.isfile(record):
        raise UsageError(f"no record at {record}")
    outputs = os.path.join(os.path.abspath(args.out), "cortex-m7.outputs.flrc")
    r = subprocess.run(["bash", BUILD_AND_RUN, record, outputs, "--report", os.path.abspath(args.out)])
    if r.returncode > 3 or not os.path.isfile(os.path.join(args.out, "footprint.json")):
        raise UsageError(f"the Cortex-M7 build or its QEMU run failed (exit {r.returncode})")
    print(f"flotilla port-report: {os.path.join(args.out, 'footprint.json')}")
    return EXIT_OK if r.returncode == 0 else EXIT_CHECKS_FAILED
