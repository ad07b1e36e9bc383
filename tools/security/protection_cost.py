#!/usr/bin/python3
"""flotilla-protection-cost: what each DDS Security protection kind costs on the bare DDS round trip
(tools/security/README.md, governance section).

    protection_cost.py --out DIR [--domain D] [--duration S] [--warmup S] [--rate-hz F]
                       [--transports udp,both] [--variants NAME,...] [--passes N]
                       [--bin-dir DIR] [--constants FILE]

For each governance variant (below; "off" is security off) the fleet's keys are made in a temporary
folder (make_fleet_pki.py, the tools' identities dds_ping and dds_pong on domain D) and one
flotilla-dds-pingpong pong and one ping (--rate-hz, default 100, for --duration S, default 10,
after --warmup S, default 1) run on domain D (default 200, a domain no test uses) with each
transport asked. One measurement at a time; the list of variants is run --passes times (default
2), in order and then in reverse, alternating, so that the machine's slow drifts fall on every
variant. Writes DIR/protection_cost.json and DIR/protection_cost.csv: per variant, transport and
pass (and the median over the passes) the round trip p50/p90/p99 in microseconds, answered/sent,
and the CPU seconds of the pong and the ping together (getrusage of each through os.wait4: user +
system, from start to exit, join and handshakes included). Prints one line per measurement and
then the table. Exit codes: 0 every measurement answered, 1 one failed, 2 bad usage.
"""
import argparse
import csv
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_fleet_pki  # noqa: E402
import security_documents  # noqa: E402

SOURCE_DIR = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEFAULT_BIN_DIR = os.environ.get("FLOTILLA_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
PINGPONG = "flotilla-dds-pingpong"
TRANSPORTS = ("shm", "udp", "both")
# name: (rtps_protection_kind, topic metadata_protection_kind, topic data_protection_kind), or
# None for security off. Discovery and liveliness are ENCRYPT in every secured variant.
VARIANTS = {
    "off": None,
    "default": ("NONE", "ENCRYPT", "ENCRYPT"),
    "meta_sign": ("NONE", "SIGN", "ENCRYPT"),
    "meta_none": ("NONE", "NONE", "ENCRYPT"),
    "data_sign": ("NONE", "SIGN", "SIGN"),
    "rtps_sign": ("SIGN", "ENCRYPT", "ENCRYPT"),
    "rtps_encrypt": ("ENCRYPT", "NONE", "NONE"),
}
MATCH_TIMEOUT_S = 15  # flotilla-dds-pingpong's ping gives up after 15 s without a pong
CSV_FIELDS = ("variant", "transport", "pass", "rtps", "metadata", "data", "p50_us", "p90_us", "p99_us",
              "answered", "sent", "cpu_s", "pong_cpu_s", "ping_cpu_s")


def describe(name):
    kinds = VARIANTS[name]
    if kinds is None:
        return "security off"
    return "rtps %s, metadata %s, data %s" % kinds


def _list(text, allowed, what, parser):
    items = [item.strip() for item in text.split(",") if item.strip()]
    bad = [item for item in items if item not in allowed]
    if not items or bad:
        parser.error("--%s takes a comma-separated list of %s (got %r)" % (what, ", ".join(allowed), text))
    if len(set(items)) != len(items):
        parser.error("--%s names %r twice" % (what, text))
    return items


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="protection_cost.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="folder of protection_cost.json and .csv (made)")
    parser.add_argument("--domain", type=int, default=200, help="a free DDS domain (default: %(default)s)")
    parser.add_argument("--duration", type=float, default=10.0, help="measured seconds per run (default: %(default)s)")
    parser.add_argument("--warmup", type=float, default=1.0, help="seconds not measured (default: %(default)s)")
    parser.add_argument("--rate-hz", type=float, default=100.0, help="pings a second (default: %(default)s)")
    parser.add_argument("--transports", default="udp,both", help="of %s (default: %%(default)s)" % ", ".join(TRANSPORTS))
    parser.add_argument("--variants", default=",".join(VARIANTS),
                        help="of %s (default: all)" % ", ".join(VARIANTS))
    parser.add_argument("--passes", type=int, default=2, help="runs of the whole list (default: %(default)s)")
    parser.add_argument("--bin-dir", default=DEFAULT_BIN_DIR, help="where %s is (default: %%(default)s)" % PINGPONG)
    parser.add_argument("--constants", help="fleet_constants.json (default: BIN_DIR/fleet_constants.json)")
    args = parser.parse_args(argv)
    args.transports = _list(args.transports, TRANSPORTS, "transports", parser)
    args.variants = _list(args.variants, list(VARIANTS), "variants", parser)
    if not 0 < args.duration <= 3600 or not 0 <= args.warmup <= 600:
        parser.error("--duration must be in (0, 3600] s and --warmup in [0, 600] s")
    if not 1 <= args.rate_hz <= 10000 or not 1 <= args.passes <= 20:
        parser.error("--rate-hz must be in [1, 10000] and --passes in 1..20")
    args.pingpong = os.path.join(args.bin_dir, PINGPONG)
    if not os.access(args.pingpong, os.X_OK):
        parser.error("%s is not there or not executable; build first (tools/setup.sh) or give --bin-dir" % args.pingpong)
    args.constants = args.constants or os.path.join(args.bin_dir, "fleet_constants.json")
    try:
        with open(args.constants) as f:
            args.names = json.load(f)
    except (OSError, ValueError) as e:
        parser.error("cannot read the fleet constants %s (%s); build first (tools/setup.sh)" % (args.constants, e))
    if not 0 <= args.domain <= args.names["max_domain_id"]:
        parser.error("--domain must be 0..%d" % args.names["max_domain_id"])
    return args


def make_keys(work, args):
    """{variant: key folder (None for off)}, each made with its governance."""
    keys = {}
    for name in args.variants:
        kinds = VARIANTS[name]
        if kinds is None:
            keys[name] = None
            continue
        folder = os.path.join(work, name)
        rtps, metadata, data = kinds
        make_fleet_pki.make_fleet_pki(folder, args.names, 1, args.domain, ("dds_ping", "dds_pong"),
                                      rtps_protection=rtps, tool_domain=args.domain,
                                      metadata_protection=metadata, data_protection=data)
        keys[name] = folder
    return keys


def schedule(args):
    """[(pass, variant, transport)]: the variants in order, then reversed, alternating by pass."""
    order = []
    for k in range(1, args.passes + 1):
        variants = args.variants if k % 2 == 1 else list(reversed(args.variants))
        order += [(k, name, transport) for name in variants for transport in args.transports]
    return order


def cpu_seconds(usage):
    return usage.ru_utime + usage.ru_stime


def reap(proc):
    """Waits for `proc` with os.wait4: (exit code, its CPU seconds)."""
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, cpu_seconds(usage)


def exited(proc, timeout_s):
    """Whether `proc` ended within timeout_s, left unreaped (waitid WNOWAIT) so that reap() gets its usage."""
    deadline = time.monotonic() + timeout_s
    while True:
        if os.waitid(os.P_PID, proc.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None:
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.05)


def stop(proc, timeout_s=20):
    """SIGTERM (the ping-pong stops cleanly on it), SIGKILL after timeout_s; then reaps it."""
    if not exited(proc, 0):
        proc.terminate()
        if not exited(proc, timeout_s):
            proc.kill()
    return reap(proc)


def measure(args, keys_dir, transport, json_path, log_path):
    """One pong and one ping on args.domain: the row's measured values (None where not measured)."""
    common = ["--domain", str(args.domain), "--transport", transport]
    if keys_dir:
        common += ["--security-dir", keys_dir]
    run_s = args.duration + args.warmup
    with open(log_path, "w") as log:
        pong = subprocess.Popen([args.pingpong, "--role", "pong", "--duration", str(run_s + MATCH_TIMEOUT_S + 60)]
                                + common, stdout=log, stderr=subprocess.STDOUT)  # Fast DDS logs on stdout
        try:
            ping = subprocess.Popen([args.pingpong, "--role", "ping", "--rate-hz", str(args.rate_hz),
                                     "--duration", str(args.duration), "--warmup", str(args.warmup), "--out", json_path]
                                    + common, stdout=log, stderr=subprocess.STDOUT)
            try:
                exited(ping, run_s + MATCH_TIMEOUT_S + 60)
            finally:
                ping_rc, ping_cpu = stop(ping)
        finally:
            _, pong_cpu = stop(pong)
    row = {"p50_us": None, "p90_us": None, "p99_us": None, "answered": 0,
           "sent": int(round(args.duration * args.rate_hz)), "cpu_s": round(ping_cpu + pong_cpu, 3),
           "pong_cpu_s": round(pong_cpu, 3), "ping_cpu_s": round(ping_cpu, 3), "exit_code": ping_rc}
    row["first_error"] = first_error(log_path)
    try:
        with open(json_path) as f:
            report = json.load(f)
    except (OSError, ValueError):
        return row
    row.update(answered=report.get("answered", 0), sent=report.get("sent", row["sent"]))
    if row["answered"] > 0:
        trip = report.get("round_trip_us") or {}
        row.update(p50_us=trip.get("p50"), p90_us=trip.get("p90"), p99_us=trip.get("p99"))
    return row


def first_error(log_path):
    """The first error Fast DDS or the ping-pong logged in this measurement (colour codes removed), or None."""
    with open(log_path, errors="replace") as f:
        for line in f:
            line = re.sub(r"\x1b\[[0-9;]*m", "", line).strip()
            if "Error]" in line or "no pong matched" in line:
                return line
    return None


def _clock(seconds):
    seconds = int(round(max(0.0, seconds)))
    return "%d min %02d s" % divmod(seconds, 60) if seconds >= 60 else "%d s" % seconds


def _us(value):
    return "-" if value is None else "%.0f" % value


def run_all(args, keys, work):
    rows, order = [], schedule(args)
    started = time.monotonic()
    for k, (pass_no, name, transport) in enumerate(order, start=1):
        tag = "%s-%s-%d" % (name, transport, pass_no)
        row = measure(args, keys[name], transport, os.path.join(work, tag + ".json"), os.path.join(work, tag + ".log"))
        kinds = VARIANTS[name] or ("-", "-", "-")
        row.update(variant=name, transport=transport, rtps=kinds[0], metadata=kinds[1], data=kinds[2])
        row["pass"] = pass_no
        rows.append(row)
        left = (time.monotonic() - started) / k * (len(order) - k)
        print("[%d/%d] pass %d %-12s %-4s p50 %s us p99 %s us, %d/%d answered, CPU %.2f s (about %s left)"
              % (k, len(order), pass_no, name, transport, _us(row["p50_us"]), _us(row["p99_us"]), row["answered"],
                 row["sent"], row["cpu_s"], _clock(left)), flush=True)
        if row["answered"] == 0:
            print("    no answer (ping exit %s); first error: %s" % (row["exit_code"], row["first_error"]), flush=True)
    return rows


def medians(args, rows):
    """One row per variant and transport: the median over the passes of each measured value."""
    out = []
    for name in args.variants:
        for transport in args.transports:
            runs = [r for r in rows if r["variant"] == name and r["transport"] == transport]
            row = {key: runs[0][key] for key in ("variant", "transport", "rtps", "metadata", "data")}
            row["pass"] = "median"
            for key in ("p50_us", "p90_us", "p99_us", "cpu_s", "pong_cpu_s", "ping_cpu_s"):
                values = [r[key] for r in runs if r[key] is not None and r["answered"] > 0]
                row[key] = round(statistics.median(values), 1 if key.endswith("_us") else 3) if values else None
            row["answered"] = sum(r["answered"] for r in runs)
            row["sent"] = sum(r["sent"] for r in runs)
            out.append(row)
    return out


def write_outputs(args, rows, median_rows):
    os.makedirs(args.out, exist_ok=True)
    document = {"domain": args.domain, "duration_s": args.duration, "warmup_s": args.warmup, "rate_hz": args.rate_hz,
                "passes": args.passes, "transports": args.transports, "variants": args.variants,
                "discovery_protection": "ENCRYPT", "liveliness_protection": "ENCRYPT",
                "cpu_count": os.cpu_count(), "load_average": list(os.getloadavg()),
                "rows": rows, "median": median_rows}
    with open(os.path.join(args.out, "protection_cost.json"), "w") as f:
        json.dump(document, f, indent=2)
    with open(os.path.join(args.out, "protection_cost.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows + median_rows)


def print_table(args, rows, median_rows):
    """The median table, with each pass's p50 and p99 beside it."""
    header = ("variant", "rtps/meta/data", "transport", "p50 us", "p90 us", "p99 us", "p50 by pass",
              "p99 by pass", "answered/sent", "CPU s")
    lines = [header]
    for m in median_rows:
        runs = [r for r in rows if r["variant"] == m["variant"] and r["transport"] == m["transport"]]
        lines.append((m["variant"], "%s/%s/%s" % (m["rtps"], m["metadata"], m["data"]), m["transport"], _us(m["p50_us"]),
                      _us(m["p90_us"]), _us(m["p99_us"]), " ".join(_us(r["p50_us"]) for r in runs),
                      " ".join(_us(r["p99_us"]) for r in runs), "%d/%d" % (m["answered"], m["sent"]),
                      "-" if m["cpu_s"] is None else "%.2f" % m["cpu_s"]))
    widths = [max(len(str(line[c])) for line in lines) for c in range(len(header))]
    for line in lines:
        print("  ".join(str(cell).ljust(width) for cell, width in zip(line, widths)).rstrip())


def main(argv=None):
    args = parse_args(argv)
    count = len(schedule(args))
    print("protection cost: %d variants x %d transports x %d passes = %d runs of %.0f s on domain %d (about %s)"
          % (len(args.variants), len(args.transports), args.passes, count, args.duration, args.domain,
             _clock(count * (args.duration + args.warmup + 3))), flush=True)
    with tempfile.TemporaryDirectory(prefix="flotilla-protection-cost-") as work:
        try:
            keys = make_keys(work, args)
        except (RuntimeError, ValueError, OSError) as e:
            print("protection_cost.py: cannot make the keys: %s" % e, file=sys.stderr)
            return 1
        rows = run_all(args, keys, work)
    median_rows = medians(args, rows)
    write_outputs(args, rows, median_rows)
    print_table(args, rows, median_rows)
    print("wrote %s and protection_cost.csv" % os.path.join(args.out, "protection_cost.json"))
    failed = [r for r in rows if r["answered"] == 0]
    if failed:
        names = sorted({"%s/%s" % (r["variant"], r["transport"]) for r in failed})
        print("protection_cost.py: %d measurement(s) had no answer: %s" % (len(failed), ", ".join(names)), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        sys.exit(130)
