"""`flotilla timing`: the fleet measured like a HIL bench (every process writing its timing
report), beside cyclictest and a bare DDS round trip in the same run; timing.json, figures, the
side-by-side table and the verdicts against firmware.timing_budget."""

import json
import math
import os
import shutil
import subprocess
import sys
import time

from launcher import paths, security, security_cost
from launcher.common import EXIT_CHECKS_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, UsageError, run_err, write_json
from launcher.options import domain_id, existing_file, key_value, make_out_dir, positive_float
from launcher.run import cmd_run
from launcher.scenario import scenario_info

TIMING_DEFAULT_DURATION_S = 60.0


def add_parser(subparsers):
    p = subparsers.add_parser(
        "timing",
        help="measure the fleet like a HIL bench: wake-up, compute, sensor-to-actuator latency, "
             "overruns, heap allocations and page faults, beside cyclictest and a bare DDS "
             "round trip run at the same time",
        description="Run the fleet (as `flotilla run`) with every process writing its timing "
                    "report, and in the same run cyclictest at the control period and the "
                    "vessels' SCHED_FIFO priority (real time) and a bare Fast DDS ping-pong with "
                    "the fleet's transport and QoS on the next domain id. Writes "
                    "DIR/timing.json, DIR/timing_*.png and the run's own outputs, and prints a "
                    "side-by-side table and the verdicts against firmware.timing_budget.",
        epilog="Exit codes: 0 every verdict passed, 1 a verdict failed or the run failed, "
               "2 bad usage or config, 130 interrupted. Lockstep runs report compute time, "
               "allocations and page faults only.")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario YAML file")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--duration", type=positive_float, metavar="S", default=TIMING_DEFAULT_DURATION_S,
                   help=f"mission length in s (default {TIMING_DEFAULT_DURATION_S:g})")
    p.add_argument("--load", choices=["none", "cpu"], default="none",
                   help="cpu: one busy-looping process per CPU at normal priority for the whole run")
    p.add_argument("--clock", choices=["realtime", "lockstep"], default="realtime",
                   help="default realtime; lockstep reports compute time only")
    p.add_argument("--transport", choices=["shm", "udp", "both"],
                   help="DDS transport (default: the scenario's fleet.transport)")
    p.add_argument("--domain", type=domain_id, metavar="D",
                   help="DDS domain id of the fleet (default: the scenario's); the ping-pong "
                        "baseline uses the next one")
    p.add_argument("--set", dest="overrides", action="append", default=[], type=key_value,
                   metavar="KEY=VALUE", help="override a scenario value (repeatable)")
    p.add_argument("--no-plots", action="store_true", help="draw no figures")
    p.add_argument("--security-cost", action="store_true",
                   help="run twice, fleet.security on then off (DIR/security_on, DIR/security_off), and "
                        "write the cost of DDS Security side by side (DIR/security_cost.json, .csv)")
    p.set_defaults(func=cmd_timing)


def _cyclictest(info, timing_dir, logs, duration_s):
    """cyclictest at the control period and the vessels' SCHED_FIFO priority; every wake-up later
    than a tenth of the period time-stamped (--spike: its wake-up on CLOCK_MONOTONIC, in us, on
    stdout at the end: DIR/timing/cyclictest_spikes.txt), the stalls the report attributes
    the vessels' overruns to."""
    rt = info["realtime"]
    period_us = int(round(1e6 / float(info["control_rate_hz"])))
    cyclictest = shutil.which("cyclictest") or "/usr/bin/cyclictest"
    if not os.path.exists(cyclictest):
        raise UsageError("cyclictest not found (Debian package rt-tests; tools/setup.sh installs it)")
    argv = [cyclictest, "-t1", f"-p{int(rt['fifo_priority'])}", f"-i{period_us}",
            f"-D{int(math.ceil(duration_s + 5))}", "-q", "--default-system",
            "-h", "100000", "--histfile", os.path.join(timing_dir, "cyclictest_histogram.txt"),
            "--json", os.path.join(timing_dir, "cyclictest.json"),
            f"--spike={max(1, period_us // 10)}", "--spike-nodes=4096"]
    if rt["lock_memory"]:
        argv.append("-m")
    if int(rt["cpu"]) >= 0:
        argv += ["-a", str(int(rt["cpu"]))]
    return subprocess.Popen(argv, stdout=open(os.path.join(timing_dir, "cyclictest_spikes.txt"), "w"),
                            stderr=open(os.path.join(logs, "cyclictest.log"), "w"), start_new_session=True)


def observe_fifo_priority(pid, wait_s=3.0):
    """The SCHED_FIFO priority a process's threads actually run at, read from the kernel
    (/proc/PID/task/*/stat: rt_priority, policy 1 = SCHED_FIFO) within wait_s of its start; 0 if
    none of its threads runs SCHED_FIFO by then (or it has ended)."""
    deadline = time.monotonic() + wait_s
    while True:
        best = 0
        try:
            for tid in os.listdir(f"/proc/{pid}/task"):
                with open(f"/proc/{pid}/task/{tid}/stat", encoding="ascii") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
                # after "(comm)": state is field 3; rt_priority is field 40, policy field 41
                rt_priority, policy = int(fields[40 - 3]), int(fields[41 - 3])
                if policy == 1:
                    best = max(best, rt_priority)
        except (OSError, ValueError, IndexError):
            pass
        if best > 0 or time.monotonic() > deadline:
            return best
        time.sleep(0.05)


def _pingpong(args, info, timing_dir, logs, duration_s):
    """The bare DDS round trip with the fleet's transport and comms priority, on the next domain."""
    pingpong = paths.find_binary(paths.PINGPONG_BINARY)
    domain = security.baseline_domain(args.domain)
    # the fleet's comms scheduling and security, so that the baseline is the same DDS path
    common = ["--domain", str(domain), "--transport", args.transport,
              "--fifo-priority", str(int(info["realtime"]["comms_fifo_priority"]))]
    keys = security.fleet_keys(info, args.out, int(args.domain))
    if keys:
        common += ["--security-dir", keys]
    pong = subprocess.Popen(
        [pingpong, "--role", "pong", "--duration", str(duration_s + 60)] + common,
        stdout=subprocess.DEVNULL, stderr=open(os.path.join(logs, "dds-pong.log"), "w"),
        start_new_session=True)
    ping = subprocess.Popen(
        [pingpong, "--role", "ping", "--rate-hz", str(info["control_rate_hz"]),
         "--duration", str(duration_s), "--warmup", "1",
         # round trips and sends held up longer than a fifth of the period: the report's stalls
         "--slow-us", str(max(1, int(round(2e5 / float(info["control_rate_hz"]))))),
         "--out", os.path.join(timing_dir, "dds_pingpong.json")] + common,
        stdout=subprocess.DEVNULL, stderr=open(os.path.join(logs, "dds-ping.log"), "w"),
        start_new_session=True)
    return pong, ping


def _start_baselines(args, info, timing_dir, duration_s):
    """cyclictest and the DDS ping-pong (real time), the CPU hogs (--load cpu)."""
    procs = {}
    logs = os.path.join(args.out, "logs")
    if args.clock == "realtime":
        procs["cyclictest"] = _cyclictest(info, timing_dir, logs, duration_s)
        # what cyclictest's measuring thread was granted, as the kernel reports it (timing_report)
        write_json(os.path.join(timing_dir, "cyclictest_sched.json"),
                   {"observed_fifo_priority": observe_fifo_priority(procs["cyclictest"].pid)})
        procs["dds-pong"], procs["dds-ping"] = _pingpong(args, info, timing_dir, logs, duration_s)
    if args.load == "cpu":
        for k in range(os.cpu_count() or 1):
            procs[f"cpu-hog-{k}"] = subprocess.Popen(
                [sys.executable, "-c", "while True: pass"], stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, start_new_session=True)
    return procs


def _stop_baselines(procs, wait_s):
    """Lets cyclictest and the ping finish (up to wait_s), then stops everything left."""
    deadline = time.monotonic() + wait_s
    for name in ("cyclictest", "dds-ping"):
        p = procs.get(name)
        if p is not None:
            try:
                p.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                run_err(f"{name} did not end in time; stopping it")
    for p in procs.values():
        if p.poll() is None:
            p.terminate()
    for p in procs.values():
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def _prepare(args):
    """The scenario validated, the defaults filled in, DIR/timing emptied of old reports; (info,
    the timing report module)."""
    existing_file(args.scenario)
    args.duration = float(args.duration)
    overrides = list(args.overrides) + [f"duration_s={args.duration}"]
    info = scenario_info(args.scenario, overrides)
    if args.domain is None:
        args.domain = int(info["domain_id"])
    if args.transport is None:
        args.transport = str(info["transport"])
    timing = paths.load_module("flotilla_timing_report", paths.TIMING_MODULE)
    make_out_dir(args.out)
    timing_dir = os.path.join(args.out, "timing")
    for d in (timing_dir, os.path.join(args.out, "logs")):
        os.makedirs(d, exist_ok=True)
    for name in os.listdir(timing_dir):  # a report must come from this run only
        if name.endswith(".json") or name.endswith(".txt"):
            os.remove(os.path.join(timing_dir, name))
    args.timing_dir = timing_dir
    return info, timing


def _print_report(args, report, timing, path):
    print()
    print(f"timing: {len(report['vessels'])} vessels, {args.clock} clock, load {args.load}, "
          f"{args.duration:g} s; {report['note']}")
    m = report["machine"]
    print(f"machine: {m['cpus']} CPUs, kernel {m['kernel']}, preemption {m['preemption'] or 'unknown'}, "
          f"virtualization {m['virtualization'] or 'none seen'}")
    for line in timing.side_by_side(report):
        print("  " + line)
    for key, value in report.get("ratios", {}).items():
        print(f"  {key:<54} {value:.2f}")
    if "cyclictest" in report:
        print(f"  {'cyclictest wake-ups later than one period':<54} "
              f"{report['cyclictest']['wakeups_later_than_period']}")
    for line in timing.stall_attribution.attribution_table(report):
        print("  " + line)
    print()
    for line in timing.verdict_table(report):
        print("  " + line)
    print(f"wrote {path}")


def cmd_timing(args):
    if getattr(args, "security_cost", False):
        return security_cost.cmd_security_cost(args, cmd_timing)
    info, timing = _prepare(args)
    procs = {}
    try:
        procs = _start_baselines(args, info, args.timing_dir, args.duration)
        run_rc = cmd_run(args)
    finally:
        _stop_baselines(procs, wait_s=15.0 if args.clock == "realtime" else 0.0)
    if run_rc == EXIT_INTERRUPTED or run_rc == EXIT_USAGE:
        return run_rc
    extra = {"run_exit_code": run_rc}
    try:
        report, histograms = timing.build_report(args.timing_dir, info, args.clock, args.load, args.duration,
                                                 args.transport, extra)
    except timing.TimingInputError as e:
        run_err(f"no timing report: {e}")
        return EXIT_CHECKS_FAILED
    report["pass"] = report["pass"] and run_rc == EXIT_OK
    path = os.path.join(args.out, "timing.json")
    with open(path, "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)
    if not args.no_plots and report["vessels"]:
        try:
            paths.load_module("flotilla_plot_timing", paths.TIMING_PLOT_SCRIPT).plot_timing(
                args.out, report, histograms)
        except Exception as e:  # the report stands without its figures
            run_err(f"could not draw the timing figures: {e}")
    _print_report(args, report, timing, path)
    if run_rc != EXIT_OK:
        run_err("the fleet run itself failed (see above); the timing run is failed")
    return EXIT_OK if report["pass"] else EXIT_CHECKS_FAILED
