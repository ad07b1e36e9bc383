"""`flotilla timing --security-cost`: the cost of DDS Security, measured side by side in one run.
The timing run (fleet, cyclictest, bare DDS ping-pong) twice, one after the other on the same
machine: with fleet.security on (DIR/security_on) and off (DIR/security_off). Then
DIR/security_cost.json and DIR/security_cost.csv hold, on vs off: the bare DDS round trip p50/p99,
the sensor-to-actuator p50/p99 (the worst vessel), CPU seconds and peak resident memory per
process (processes.json: getrusage), and the start-up time (gateway start to mission start: discovery, authentication, matching)."""

import copy
import csv
import os

from launcher.common import EXIT_CHECKS_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, read_json, run_err, write_json

MODES = ("on", "off")


def _worst(vessels, key, p):
    values = [v[key][p] for v in vessels if v.get(key)]
    return max(values) if values else None


def _rows(run_dir):
    """[(quantity, unit, value)] of one of the two runs (None where it is missing)."""
    timing = read_json(os.path.join(run_dir, "timing.json")) or {}
    metrics = read_json(os.path.join(run_dir, "metrics.json")) or {}
    processes = read_json(os.path.join(run_dir, "processes.json")) or []
    dds = timing.get("dds_round_trip_us") or {}
    vessels = timing.get("vessels", [])
    rows = [("bare DDS round trip p50", "us", dds.get("p50")), ("bare DDS round trip p99", "us", dds.get("p99")),
            ("sensor-to-actuator p50 (worst vessel)", "us", _worst(vessels, "sensor_to_actuator_us", "p50")),
            ("sensor-to-actuator p99 (worst vessel)", "us", _worst(vessels, "sensor_to_actuator_us", "p99")),
            ("start-up: gateway start to mission start", "s", metrics.get("mission_start_after_s"))]
    for p in processes:
        label = f"vessel {p['vessel_id']}" if p["role"] == "vessel" else p["role"]
        rows.append((f"{label} CPU", "s", p.get("cpu_s")))
        rows.append((f"{label} peak RSS", "MiB", round(p["max_rss_kib"] / 1024.0, 1) if p.get("max_rss_kib") else None))
    return rows


def _table(out_dir):
    on, off = (dict(((q, u), v) for q, u, v in _rows(os.path.join(out_dir, f"security_{m}"))) for m in MODES)
    table = []
    for (quantity, unit) in list(dict.fromkeys(list(on) + list(off))):
        a, b = on.get((quantity, unit)), off.get((quantity, unit))
        ratio = round(a / b, 3) if a is not None and b not in (None, 0) else None
        table.append({"quantity": quantity, "unit": unit, "security_on": a, "security_off": b, "on_vs_off": ratio})
    return table


def _write(out_dir, table, exit_codes):
    write_json(os.path.join(out_dir, "security_cost.json"), {"rows": table, "timing_exit_codes": exit_codes})
    with open(os.path.join(out_dir, "security_cost.csv"), "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=["quantity", "unit", "security_on", "security_off", "on_vs_off"])
        w.writeheader()
        w.writerows(table)


def _print(out_dir, table):
    def cell(v):
        return "-" if v is None else f"{v:.6g}"
    print()
    print(f"security cost, one run on this machine (on: {out_dir}/security_on, off: {out_dir}/security_off)")
    print(f"  {'quantity':<42} {'unit':<4} {'on':>10} {'off':>10} {'on/off':>7}")
    for r in table:
        print(f"  {r['quantity']:<42} {r['unit']:<4} {cell(r['security_on']):>10} {cell(r['security_off']):>10} "
              f"{cell(r['on_vs_off']):>7}")
    print(f"wrote {os.path.join(out_dir, 'security_cost.json')} and security_cost.csv")


def cmd_security_cost(args, cmd_timing):
    """Runs cmd_timing with security on, then off; 0 when both fleet runs passed and the table is
    written, 1 when a fleet run failed (the table is still written), 2 / 130 as cmd_timing."""
    from launcher.options import make_out_dir
    make_out_dir(args.out)
    exit_codes = {}
    for mode in MODES:
        sub = copy.copy(args)
        sub.out = os.path.join(args.out, f"security_{mode}")
        sub.overrides = list(args.overrides) + [f"fleet.security={mode}"]
        sub.security_cost = False
        print(f"flotilla timing --security-cost: security {mode} ({sub.out})", flush=True)
        rc = cmd_timing(sub)
        if rc in (EXIT_INTERRUPTED, EXIT_USAGE):
            return rc
        exit_codes[mode] = rc
    table = _table(args.out)
    _write(args.out, table, exit_codes)
    _print(args.out, table)
    failed = [m for m in MODES if (read_json(os.path.join(args.out, f"security_{m}", "timing.json")) or {})
              .get("run_exit_code", 1) != EXIT_OK]
    if failed:
        run_err(f"the fleet run with security {', '.join(failed)} failed; see its folder")
        return EXIT_CHECKS_FAILED
    return EXIT_OK
