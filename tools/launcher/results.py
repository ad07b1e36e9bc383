"""What the launcher prints after a run: the metrics and checks of metrics.json, the processes,
the files written; and whether an output is from this run."""

import json
import os

from launcher.common import err, run_err, signal_name


def _fmt(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return f"{value:.6g}"
    if isinstance(value, list):
        items = [_fmt(v) for v in value[:8]]
        if len(value) > 8:
            items.append(f"... ({len(value)} items)")
        return "[" + ", ".join(items) + "]"
    if value is None:
        return "null"
    return str(value)


def _flatten(obj, prefix=""):
    """Yield (dotted key, value) for every leaf of a metrics dict (lists are leaves)."""
    for key, value in obj.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _flatten(value, name + ".")
        else:
            yield name, value


def table(rows, header):
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    line = lambda r: "  " + "  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip()
    out = [line(header), line(["-" * w for w in widths])]
    out += [line(r) for r in rows]
    return "\n".join(out)


def _read_metrics(metrics_path):
    """metrics.json as a dict, or None (the reason on stderr)."""
    try:
        with open(metrics_path, "r", encoding="utf-8") as f:
            metrics = json.load(f)
    except FileNotFoundError:
        err(f"{metrics_path} not found")
        return None
    except (OSError, ValueError) as e:
        err(f"cannot read {metrics_path}: {e}")
        return None
    if not isinstance(metrics, dict):
        err(f"{metrics_path}: expected a JSON object at the top level")
        return None
    return metrics


def print_summary(metrics_path):
    """Print metrics and checks; return (n_checks, n_failed) or None if unreadable."""
    metrics = _read_metrics(metrics_path)
    if metrics is None:
        return None
    checks = metrics.get("checks")
    rows = [[k, _fmt(v)] for k, v in _flatten({k: v for k, v in metrics.items()
                                                  if k != "checks"})]
    print("\nMetrics (" + metrics_path + "):")
    print(table(rows, ["metric", "value"]) if rows else "  (none)")
    if not isinstance(checks, list):
        return 0, 0
    crow, failed, not_applicable = [], 0, 0
    for c in checks:
        c = c if isinstance(c, dict) else {}
        ok = c.get("pass") is True
        na = c.get("applicable") is False  # its window starts after the run's planned end
        not_applicable += na
        failed += not ok and not na
        crow.append(["N/A" if na else "PASS" if ok else "FAIL", c.get("metric", "?"), _fmt(c.get("value")),
                     str(c.get("bound", "")) + (f" ({c['note']})" if c.get("note") else "")])
    applicable = len(checks) - not_applicable
    print(f"\nChecks: {applicable - failed}/{applicable} passed"
          + (f", {not_applicable} not applicable (the run ends before their window)" if not_applicable else ""))
    if crow:
        print(table(crow, ["result", "metric", "value", "bound"]))
    return len(checks), failed


def print_written(out_dir, since):
    files = []
    for name in sorted(os.listdir(out_dir)):
        path = os.path.join(out_dir, name)
        try:
            st = os.stat(path)
        except OSError:
            continue
        if os.path.isfile(path) and st.st_mtime >= since:
            files.append((path, st.st_size))
    print("\nFiles written:")
    for path, size in files:
        print(f"  {path}  ({size} bytes)")
    if not files:
        print("  (none)")


def print_processes(children):
    rows = []
    for c in children:
        if c.popen is None:
            continue
        rc = c.returncode
        end = ("running" if rc is None else f"signal {signal_name(-rc)}" if rc < 0
               else f"exit {rc}")
        rows.append([c.role, "-" if c.vessel_id is None else str(c.vessel_id), str(c.pid),
                     c.status(), end, c.log])
    print("\nProcesses:")
    print(table(rows, ["role", "vessel", "pid", "status", "end", "log"]))


def error_lines(log_path, limit=3):
    """The last `limit` error lines of a process's log ("[gateway] error: ..." or "... [error] ..."),
    without their prefixes."""
    found = []
    try:
        with open(log_path, errors="replace") as f:
            for line in f:
                for marker in ("] error: ", "] [error] "):
                    if marker in line:
                        found.append(line.split(marker, 1)[1].strip())
    except OSError:
        return []
    return found[-limit:]


def print_process_errors(children):
    """On stderr, the error lines of every process that did not exit 0: why a run failed, without
    opening the logs."""
    for c in children:
        if c.popen is None or c.returncode in (0, None):
            continue
        name = c.role if c.vessel_id is None else f"{c.role} {c.vessel_id}"
        for line in error_lines(c.log):
            run_err(f"{name}: {line}")


def fresh(path, since):
    try:
        return os.path.getmtime(path) >= since
    except OSError:
        return False
