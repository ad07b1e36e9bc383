"""`flotilla faults`: a campaign of fault cases (tools/faults/campaign.py), each run as `flotilla
run` into DIR/<case>/, its figures judged against its verdict rules; verdicts.json/.md, timelines
and, with sweeps, the survival envelope."""

import json
import os
import sys
import time

from launcher import child, paths
from launcher.common import EXIT_CHECKS_FAILED, EXIT_INTERRUPTED, EXIT_OK, UsageError, run_err
from launcher.options import domain_id, existing_file, make_out_dir
from launcher.scenario import lockstep_refusal, scenario_info

NO_FIGURES = {"min_separation_m": None, "max_error_during_fault_m": None, "max_error_after_fault_m": None,
              "max_error_after_convergence_m": None, "recovery_time_s": None, "detection_latency_s": None,
              "back_to_nominal_s": None, "mode_timeline": [], "transitions_per_vessel_per_s": None,
              "lost_vessels": None}


def add_parser(subparsers):
    p = subparsers.add_parser(
        "faults",
        help="run a campaign of fault cases on the real fleet and give a verdict per case",
        description="For each case of CAMPAIGN: the campaign's scenario with the case's faults "
                    "appended, run as `flotilla run` in real time into DIR/<case>/, then the "
                    "case's figures (min separation, tracking error during and after the faults, "
                    "detection latency, recovery time, mode timeline) judged against its verdict "
                    "rules. A case with a sweep: runs once per value, into DIR/<case>/x=<value>/, "
                    "and gives its survival envelope. Writes DIR/verdicts.json, DIR/verdicts.md, "
                    "DIR/<case>/timeline.png and, with sweeps, DIR/envelope.json, envelope.md and "
                    "envelope.png.",
        epilog="Exit codes: 0 every case passed, 1 a case failed, 2 bad usage or a bad campaign or "
               "scenario (nothing started), 130 interrupted. Format: tools/README.md.")
    p.add_argument("campaign", metavar="CAMPAIGN", help="campaign YAML file")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--domain", type=domain_id, metavar="D", default=150,
                   help="DDS domain id of the runs (default 150)")
    p.add_argument("--cases", metavar="NAMES",
                   help="comma-separated case names to run (default: all); a sweep case's name selects "
                        "all its points, NAME@VALUE one of them")
    p.add_argument("--view", action="store_true",
                   help="serve each case's live web view in turn, on the scenario's shore.view_port, naming the case")
    p.add_argument("--check", action="store_true",
                   help="validate the campaign and every case's (every sweep point's) scenario, list them, "
                        "run nothing")
    p.set_defaults(func=cmd_faults)


def _campaign_module():
    return paths.load_module("flotilla_campaign", paths.CAMPAIGN_MODULE)


def _selected_cases(args, cases):
    """The cases --cases names (a sweep's name: all its points), all without it."""
    if not args.cases:
        return cases
    wanted = [c.strip() for c in args.cases.split(",") if c.strip()]
    unknown = sorted(set(wanted) - {c["name"] for c in cases} - {c["sweep"] for c in cases if "sweep" in c})
    if unknown:
        raise UsageError(f"--cases: no case {', '.join(unknown)} in {args.campaign}")
    return [c for c in cases if c["name"] in wanted or c.get("sweep") in wanted]


def _prepare_cases(args, campaign, plan, cases):
    """Every case's scenario written and validated before the first run starts:
    [(case, case_dir, scenario, overrides, info)]."""
    prepared = []
    for case in cases:
        case_dir = os.path.join(args.out, case["dir"])
        os.makedirs(case_dir, exist_ok=True)
        scenario = os.path.join(case_dir, "scenario.yaml")
        try:
            overrides = campaign.write_case_scenario(plan["scenario"], case, plan["fault_seed"], scenario)
        except campaign.CampaignError as e:
            raise UsageError(str(e)) from None
        info = scenario_info(scenario, overrides)
        refusal = lockstep_refusal(info) if case.get("clock") == "lockstep" else None
        if refusal:
            raise UsageError(f"{args.campaign}: case {case['name']}: clock lockstep: {refusal}; nothing started")
        prepared.append((case, case_dir, scenario, overrides, info))
    return prepared


def _print_check(args, prepared):
    for case, _, _, _, info in prepared:
        kinds = ", ".join(sorted(set(info.get("fault_kinds", [])))) or "none"
        left_out = f" ({len(case['left_out'])} left out at this value)" if case.get("left_out") else ""
        print(f"{case['name']}: {case['duration_s']:g} s, {case.get('clock', 'realtime')}, "
              f"{case.get('network', 'loopback')}, faults: {kinds}{left_out}")
    points = sum(1 for c, *_ in prepared if "sweep" in c)
    sweeps = len({c["sweep"] for c, *_ in prepared if "sweep" in c})
    print(f"{args.campaign}: {len(prepared)} cases valid"
          + (f" ({points} of them points of {sweeps} sweeps)" if points else "") + "; nothing run")


def _judge_case(campaign, case, case_dir, info, rc):
    """The case's result from its run's files (and its timeline figure)."""
    point = {"sweep": case["sweep"], "sweep_value": case["sweep_value"]} if "sweep" in case else {}
    vessel_ids = [int(v) for v in info["vessel_ids"]]
    try:
        figures = campaign.case_figures(case, case_dir, vessel_ids)
    except (OSError, KeyError, ValueError, TypeError) as e:
        run_err(f"case {case['name']}: no figures ({e})")
        return {"case": case["name"], "dir": case["dir"], **point, "pass": False, "run_exit_code": rc,
                "run_completed": campaign.run_completed(case_dir, rc), "error": str(e), "rules": [],
                "figures": {**NO_FIGURES, "fault_windows": campaign.fault_window_records(case)}}
    rules = campaign.judge(case, figures)
    completed = campaign.run_completed(case_dir, rc)
    ok = completed and all(r[3] for r in rules)
    try:
        paths.load_module("flotilla_plot_campaign", paths.CAMPAIGN_PLOT_SCRIPT).plot_case(
            case_dir, case["name"], campaign.read_errors(case_dir), figures, vessel_ids,
            float(case["duration_s"]))
    except Exception as e:  # the verdict stands without its figure
        run_err(f"case {case['name']}: could not draw the timeline: {e}")
    return {"case": case["name"], "dir": case["dir"], **point, "pass": ok, "run_exit_code": rc,
            "run_completed": completed, "rules": rules, "figures": figures}


def _time_left(remaining_s, done_s, wall_s):
    """'about 9 min left': the cases still to run at the pace of those run so far (wall time per
    planned second, start-up included), or at their planned length before any has run."""
    pace = wall_s / done_s if done_s > 0 else 1.0
    left = sum(remaining_s) * pace
    return f"about {left / 60:.0f} min left" if left >= 90 else f"about {left:.0f} s left"


def _run_cases(args, campaign, prepared):
    """Each case as `flotilla run`, one after the other; the results, or None if interrupted."""
    run_child = getattr(args, "run_child", None) or child.run_child
    results = []
    started, done_s = time.monotonic(), 0.0
    planned = [float(p[0]["duration_s"]) for p in prepared]
    for k, (case, case_dir, scenario, overrides, info) in enumerate(prepared):
        print(f"flotilla faults: case {k + 1}/{len(prepared)}: {case['name']} ({case['duration_s']:g} s); "
              f"{_time_left(planned[k:], done_s, time.monotonic() - started)}; outputs in {case_dir}",
              file=sys.stderr, flush=True)
        argv = [sys.executable, paths.FLOTILLA_SCRIPT, "run", scenario, "--out", case_dir,
                "--domain", str(args.domain), "--clock", case.get("clock", "realtime"), "--no-plots"] + \
            [x for kv in overrides for x in ("--set", kv)] + \
            (["--view", "--view-case", case["name"]] if getattr(args, "view", False) else [])
        rc, sig = run_child(argv)
        done_s += planned[k]
        if rc == EXIT_INTERRUPTED or sig is not None:
            return None
        results.append(_judge_case(campaign, case, case_dir, info, rc))
    return results


def cmd_faults(args):
    existing_file(args.campaign)
    campaign = _campaign_module()
    try:
        plan = campaign.load_campaign(args.campaign)
    except campaign.CampaignError as e:
        raise UsageError(str(e)) from None
    cases = _selected_cases(args, plan["cases"])  # the ordinary cases and every sweep point
    make_out_dir(args.out)
    prepared = _prepare_cases(args, campaign, plan, cases)
    if args.check:
        _print_check(args, prepared)
        return EXIT_OK
    results = _run_cases(args, campaign, prepared)
    if results is None:
        return EXIT_INTERRUPTED
    campaign.write_verdicts(args.out, plan["name"], results)
    print()
    with open(os.path.join(args.out, "verdicts.md"), encoding="utf-8") as f:
        print(f.read())
    print(f"wrote {os.path.join(args.out, 'verdicts.json')} and verdicts.md")
    sweeps = [s for s in plan["sweeps"] if any(r.get("sweep") == s["case"] for r in results)]
    if sweeps:
        write_envelope(campaign, args.out, plan["name"], sweeps, results)
    return EXIT_OK if all(r["pass"] for r in results) else EXIT_CHECKS_FAILED


def write_envelope(campaign, out_dir, campaign_name, sweeps, results):
    """DIR/envelope.json, envelope.md (printed) and envelope.png of the sweeps that ran."""
    doc = campaign.write_envelope(out_dir, campaign_name, sweeps, results)
    written = ["envelope.json", "envelope.md"]
    try:
        plotter = paths.load_module("flotilla_plot_envelope", paths.ENVELOPE_PLOT_SCRIPT)
        with open(os.path.join(out_dir, "envelope.json"), encoding="utf-8") as f:
            plotter.plot_envelope(json.load(f), os.path.join(out_dir, "envelope.png"))
        written.append("envelope.png")
    except Exception as e:  # the envelope stands without its figure
        run_err(f"could not draw the envelope: {e}")
    print()
    with open(os.path.join(out_dir, "envelope.md"), encoding="utf-8") as f:
        print(f.read())
    print(f"wrote {', '.join(os.path.join(out_dir, w) if k == 0 else w for k, w in enumerate(written))} "
          f"({len(doc['sweeps'])} sweeps)")
