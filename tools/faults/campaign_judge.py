"""A case's verdict: whether its run completed, its rules against its figures (the first always: no
vessel lost), and why it failed in words."""

import json
import os

from campaign_common import _fmt

def run_completed(run_dir, rc):
    """The case's run counts when it completed with no process dead (exit 1 may only be the base
    scenario's own checks.fleet, which a fault case is not judged by)."""
    if rc == 0:
        return True
    if rc != 1:
        return False
    try:
        with open(os.path.join(run_dir, "processes.json"), encoding="utf-8") as f:
            processes = json.load(f)
    except (OSError, ValueError):
        return False
    return all(p["status"] in ("exited", "killed by fault") for p in processes) and \
        all(p["exit_code"] in (0, 1) for p in processes if p["role"] == "gateway")


def _judge_motion(v, fig, rule):
    """Separation, tracking error after convergence, recovery, detection and return."""
    if "min_separation_m" in v:
        value = fig["min_separation_m"]
        rule("min_separation_m >=", value, v["min_separation_m"], value is not None and value >= v["min_separation_m"])
    if "max_error_after_convergence_m" in v:
        value = fig["max_error_after_convergence_m"]
        rule("max_error_after_convergence_m <=", value, v["max_error_after_convergence_m"],
             value is not None and value <= v["max_error_after_convergence_m"])
    if "recovery_within_s" in v:
        value = fig["recovery_time_s"]
        rule("recovery_time_s <=", value, v["recovery_within_s"], value is not None and value <= v["recovery_within_s"])
    if "detect_within_s" in v:
        value = fig["detection_latency_s"]
        name = "detection_latency_s (mode change on the vessel's clock - the fault's recorded start) <="
        if fig.get("faults_unrecorded"):
            name += f" [no record of the start of {', '.join(fig['faults_unrecorded'])}]"
        false = fig.get("false_detections") or []
        rule(name, value, v["detect_within_s"], value is not None and not false and value <= v["detect_within_s"])
        rule("false detections (watchers in the mode before the fault's start) ==",
             "; ".join(f"vessel {e['vessel']} at {e['t_s']:.3f} s, before the start at {fig['fault_start_s']:.3f} s"
                       for e in false) or 0, 0, not false)
    if "back_within_s" in v:
        value = fig["back_to_nominal_s"]
        rule("back_to_nominal_s <=", value, v["back_within_s"], value is not None and value <= v["back_within_s"])


def _judge_processes(v, fig, rule):
    """Thrust while dead or in failsafe, checkpoint resumes, a silent neighbour as an obstacle."""
    if "watchdog_zeroes_vessel" in v:
        value = fig["thrust_while_dead_n"]
        rule(f"thrust applied to vessel {v['watchdog_zeroes_vessel']} while dead ==", value, 0.0, value == 0.0)
    if "resumes_from_checkpoint" in v:
        value = fig["resumed_from_checkpoint"]
        rule(f"vessel {v['resumes_from_checkpoint']} resumed from its checkpoint", value, True, value is True)
    if "failsafe_thrust" in v:
        value = fig["failsafe_thrust_n"]
        held = v["failsafe_thrust"] == "held"
        rule(f"thrust applied in failsafe ({v['failsafe_thrust']}), max |tau|", value, v["failsafe_thrust"],
             value is not None and (value > 0.0 if held else value == 0.0))
    if v.get("plant_resumes_from_checkpoint"):
        value = fig["plant_resumed_from_checkpoint"]
        rule("the restarted plant resumed from its checkpoint", value, True, value is True)
        value = fig["vessels_unheard_by_restarted_plant"]
        rule("vessels whose commands the restarted plant never applied ==", value, [], value == [])
    if "min_obstacle_time_s" in v:
        value = fig["obstacle_time_s"]
        rule("silent neighbour kept as an obstacle (s, every watcher) >=", value, v["min_obstacle_time_s"],
             value is not None and value >= v["min_obstacle_time_s"])


def _judge_fleet(v, fig, rule):
    """Packets dropped, the mission kept, the gateway's rejoins and record, mode transitions."""
    for key, op in (("min_drop_ratio", ">="), ("max_drop_ratio", "<=")):
        if key in v:
            value = fig.get("network_drop_ratio")
            ok = value is not None and (value >= v[key] if op == ">=" else value <= v[key])
            rule(f"packets dropped by nftables / sent on the faulted links {op}", value, v[key], ok)
    if v.get("keeps_mission"):
        value = fig["mission_left"]
        rule("vessels that left their mission before the end ==", value, 0, value == 0)
    if "gateway_rejoins" in v:
        value = fig["gateway_rejoins"]
        rule("gateway rejoins ==", value, v["gateway_rejoins"], value == v["gateway_rejoins"])
        value = fig["truth_samples_missing"]
        rule("truth samples missing from the record ==", value, 0, value == 0)
    if "max_transitions_per_vessel_per_s" in v:
        value = fig["transitions_per_vessel_per_s"]
        rule("mode transitions per vessel per s in the faults' span (worst vessel) <=", value,
             v["max_transitions_per_vessel_per_s"], value is not None and value <= v["max_transitions_per_vessel_per_s"])


def judge(case, fig):
    """[(rule, value, limit, ok)] of the case's verdict rules, the first always: no vessel lost. A
    NaN figure fails its rule (every comparison with it is false)."""
    v = case["verdict"]
    rows = []

    def rule(name, value, limit, ok):
        rows.append((name, value, limit, bool(ok) and value is not None))

    lost = fig.get("lost_vessels")
    rule(LOST_RULE, lost, 0, lost == [])
    _judge_motion(v, fig, rule)
    _judge_processes(v, fig, rule)
    _judge_fleet(v, fig, rule)
    return rows


LOST_RULE = "vessels lost =="


def failure_reasons(result):
    """Why a case (a result of tools/flotilla faults) failed, in words: the rules that did not hold,
    a run that did not complete, figures that could not be read. Empty when it passed."""
    if result["pass"]:
        return []
    reasons = []
    if result.get("error"):
        reasons.append(f"no figures ({result['error']})")
    if not result.get("run_completed", True):
        reasons.append(f"the fleet run did not complete (exit {result['run_exit_code']})")
    for name, value, limit, ok in result["rules"]:
        if not ok:
            reasons.append(f"{name} {_fmt(limit)}: " +
                           (_fmt(value) if value is not None else "no value (its window held no data, or no record)"))
    return reasons or ["failed"]
