"""What a campaign writes: verdicts.json and verdicts.md, the survival envelope of each sweep
(envelope.json, envelope.md)."""

import json
import os

from campaign_common import _fmt, _json_safe, format_lost, value_text
from campaign_judge import failure_reasons

def write_verdicts(out_dir, campaign_name, results):
    """verdicts.json (a list, per case: case, pass, figures, rules; a sweep point also sweep and
    sweep_value) and verdicts.md."""
    entries = []
    for r in results:
        point = {"sweep": r["sweep"], "sweep_value": r["sweep_value"]} if "sweep" in r else {}
        entries.append(_json_safe({"case": r["case"], **point, "pass": r["pass"], "run_exit_code": r["run_exit_code"],
                                   **{k: v for k, v in r["figures"].items()},
                                   "rules": [{"rule": n, "value": val, "limit": lim, "pass": ok}
                                             for n, val, lim, ok in r["rules"]],
                                   "failed_because": failure_reasons(r)}))
    with open(os.path.join(out_dir, "verdicts.json"), "w", encoding="utf-8") as f:
        json.dump(entries, f, indent=1)
    lines = [f"# Fault campaign `{campaign_name}`", "",
             "| case | verdict | min separation (m) | max error during fault (m) | max error after fault (m) "
             "| detection latency (s) | recovery time (s) | back to nominal (s) | lost vessels |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        f = r["figures"]
        lines.append(f"| {r['case']} | {'pass' if r['pass'] else '**FAIL**'} | {_fmt(f['min_separation_m'])} | "
                     f"{_fmt(f['max_error_during_fault_m'])} | {_fmt(f['max_error_after_fault_m'])} | "
                     f"{_fmt(f['detection_latency_s'])} | {_fmt(f['recovery_time_s'])} | {_fmt(f['back_to_nominal_s'])} | "
                     f"{format_lost(f.get('lost_vessels'))} |")
    for r in results:
        lines += ["", f"## {r['case']}: {'pass' if r['pass'] else 'FAIL'}", ""]
        if "sweep" in r:
            lines.append(f"- sweep {r['sweep']} at x = {value_text(r['sweep_value'])}")
        if not r["pass"]:
            lines.append("- failed because: " + "; ".join(failure_reasons(r)))
        for n, val, lim, ok in r["rules"]:
            lines.append(f"- {n} {_fmt(lim)}: {_fmt(val)} ({'pass' if ok else 'FAIL'})")
        if r["run_exit_code"] != 0:
            lines.append(f"- the fleet run exited {r['run_exit_code']} (see {r.get('dir', r['case'])}/logs; 1 with no "
                         f"process dead is the base scenario's checks.fleet)")
        timeline = ", ".join(f"{m['t_s']:.2f} s vessel {m['vessel']} {m['from']}->{m['to']}"
                             for m in r["figures"]["mode_timeline"])
        lines.append("- faults: " + ("; ".join(f"{w['kind']} [{w['start_s']:g}, {w['end_s']:g}) s"
                                                + (" (left out at this value)" if w.get("left_out") else "")
                                                for w in r["figures"]["fault_windows"]) or "none"))
        if r["figures"].get("fault_start_by"):
            lines.append(f"- the fault's recorded start: {r['figures']['fault_start_s']:.3f} s (by "
                         f"{r['figures']['fault_start_by']}, DIR/faults/)")
        lines.append(f"- mode timeline: {timeline or 'no transition'}")
    with open(os.path.join(out_dir, "verdicts.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return entries


ENVELOPE_FIGURES = ("min_separation_m", "max_error_after_fault_m", "recovery_time_s", "lost_vessels")


def sweep_envelope(sweep, results):
    """The survival envelope of one sweep (a `sweeps` entry of load_campaign) from the results of its
    points that ran: envelope, the largest value that passed with every smaller value (None if the
    smallest failed); all_passed; first_failure {value, failed_because}; passed_above (values that
    passed above the first failure: the pass/fail pattern is not monotone); per value pass and the
    figures."""
    points = sorted((r for r in results if r.get("sweep") == sweep["case"]), key=lambda r: r["sweep_value"])
    envelope, first_failure = None, None
    for r in points:
        if not r["pass"]:
            first_failure = r
            break
        envelope = r["sweep_value"]
    passed_above = [r["sweep_value"] for r in points
                    if first_failure is not None and r["sweep_value"] > first_failure["sweep_value"] and r["pass"]]
    return {
        "case": sweep["case"], "parameter": sweep["parameter"], "unit": sweep.get("unit", ""),
        "values": [r["sweep_value"] for r in points],
        "pass": [bool(r["pass"]) for r in points],
        "envelope": envelope,
        "all_passed": bool(points) and first_failure is None,
        "first_failure": None if first_failure is None else {"value": first_failure["sweep_value"],
                                                             "failed_because": failure_reasons(first_failure)},
        "passed_above": passed_above,
        "points": [{"case": r["case"], "value": r["sweep_value"], "pass": bool(r["pass"]),
                    **{k: r["figures"].get(k) for k in ENVELOPE_FIGURES},
                    "failed_because": failure_reasons(r)} for r in points],
    }


def _with_unit(value, unit):
    return value_text(value) + (f" {unit}" if unit else "")


def envelope_value_text(entry):
    """The largest value survived, in words: "0.2", "0.5 (all passed)", "none (the smallest, 0, failed)"."""
    if not entry["values"]:
        return "none (no point ran)"
    if entry["envelope"] is None:
        return f"none (the smallest, {_with_unit(entry['values'][0], entry['unit'])}, failed)"
    text = _with_unit(entry["envelope"], entry["unit"])
    return text + " (all passed)" if entry["all_passed"] else text


def write_envelope(out_dir, campaign_name, sweeps, results):
    """envelope.json ({campaign, sweeps: [sweep_envelope of each]}, non-finite figures as null) and
    envelope.md; returns the document (figures as they are)."""
    doc = {"campaign": campaign_name, "sweeps": [sweep_envelope(s, results) for s in sweeps]}
    with open(os.path.join(out_dir, "envelope.json"), "w", encoding="utf-8") as f:
        json.dump(_json_safe(doc), f, indent=1)
    # the words from the figures as they are (a recovery that never came is "never", not null)
    lines = [f"# Survival envelope of the campaign `{campaign_name}`", "",
             "| sweep | parameter | values tried | largest value survived | first failing value | failed because |",
             "|---|---|---|---|---|---|"]
    for e in doc["sweeps"]:
        unit = f" ({e['unit']})" if e["unit"] else ""
        ff = e["first_failure"]
        failing = "-" if ff is None else value_text(ff["value"])
        if e["passed_above"]:
            failing += f" (but {', '.join(value_text(v) for v in e['passed_above'])} passed)"
        because = "-" if ff is None else "; ".join(ff["failed_because"])
        lines.append(f"| {e['case']} | {e['parameter']}{unit} | {', '.join(value_text(v) for v in e['values'])} | "
                     f"{envelope_value_text(e)} | {failing} | {because} |")
    for e in doc["sweeps"]:
        lines += ["", f"## {e['case']}: {e['parameter']}", "",
                  "| x | verdict | min separation (m) | max error after fault (m) | recovery time (s) | lost vessels |",
                  "|---|---|---|---|---|---|"]
        for p in e["points"]:
            lines.append(f"| {value_text(p['value'])} | {'pass' if p['pass'] else '**FAIL**'} | "
                         f"{_fmt(p['min_separation_m'])} | {_fmt(p['max_error_after_fault_m'])} | "
                         f"{_fmt(p['recovery_time_s'])} | {format_lost(p['lost_vessels'])} |")
    with open(os.path.join(out_dir, "envelope.md"), "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return doc
