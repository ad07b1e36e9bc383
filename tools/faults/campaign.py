#!/usr/bin/python3
"""Fault campaigns for `tools/flotilla faults`: the campaign file (with its sweeps), the figures of
one case from its run directory, the verdict against the case's rules and the survival envelope of
each sweep. Standard library and python3-yaml.

This module is the campaigns' one entry point (loaded by path by tools/launcher/faults.py and the
tests); the code is in its sibling modules, whose names it re-exports:
    campaign_common   keys, constants, CampaignError, value_text, figures in words
    campaign_sweep    sweep: checked, $x substituted, vessels:/count: expanded, empty faults, points
    campaign_file     load_campaign, write_case_scenario, fault_windows
    campaign_figures  case_figures and the readers of a run's files
    campaign_judge    run_completed, judge, failure_reasons
    campaign_report   verdicts.json/.md, sweep_envelope, envelope.json/.md

Campaign file (YAML):
    name: default
    scenario: ../paper.yaml          # relative to the campaign file
    fault_seed: 1                    # optional, fleet.fault_seed of every case
    cases:
      - name: random_loss_20
        duration_s: 60
        network: loopback            # optional; namespaces: one network namespace per process, the
                                     # network faults applied by nftables (tools/netns/README.md)
        clock: realtime              # optional; lockstep (deterministic) takes the plant's sensor
                                     # and actuator kinds but dropout (tools/README.md)
        set: {fleet.sensor_stale_action: hold_last_command}   # optional scenario overrides
        faults: [ ...entries of the scenario's `faults:` (common/config/README.md)... ]
        verdict:                     # every rule given must hold
          min_separation_m: 3.0                # over the whole run
          converged_after_s: 30                # "after convergence" starts here (default 30)
          max_error_after_convergence_m: 0.1   # max |p_i - p_di| from converged_after_s on
          max_error_after_fault_m: 0.05        # and back within this ...
          recovery_within_s: 20                # ... at most this long after the last fault ends
          detect_within_s: 0.5                 # a neighbour-lost degradation of the watchers ...
          back_within_s: 1.0                   # ... and their return to nominal after the fault
          watchers: [1, 3, 4]                  # vessels expected to detect (default: all)
          detect_mode: degraded                # or failsafe (own sensor stale), the mode to enter
          watchdog_zeroes_vessel: 3            # its applied thrust is 0 while it is dead
          resumes_from_checkpoint: 3           # its restart read its checkpoint
          plant_resumes_from_checkpoint: true  # a restarted plant resumed the water from its checkpoint
          failsafe_thrust: zero                # or held: the watchers' applied thrust in the fault
                                               # window (after 0.2 s), 0 or not (trajectory.csv)
          min_obstacle_time_s: 9               # each watcher kept a silent neighbour as an obstacle
                                               # (telemetry obstacle_count) this long in the fault
          min_drop_ratio: 0.17                 # namespaces: packets nftables dropped on the faulted
          max_drop_ratio: 0.23                 # links / packets sent on them, over the whole run
          keeps_mission: true                  # no vessel left its mission (mode reason "no mission")
                                               # before the end of the run
          gateway_rejoins: 1                   # the gateway restarted and rejoined this often, and its
                                               # record is whole (no truth sample missing)
          max_transitions_per_vessel_per_s: 1.0  # no vessel changed mode more often than this (modes.csv,
                                               # from the first fault's start to the last one's end)
        # always, with no key: no vessel lost (metrics.json lost_vessels, else a non-finite state in
        # trajectory.csv)

Sweeps. A case with a `sweep:` map runs once per value, each run a case of its own named
`<case>@<value>` in DIR/<case>/x=<value>/ (value written compactly: 0.1, 10):
      - name: plant_link_loss
        duration_s: 70
        sweep:
          parameter: loss probability on the plant's links   # the axis label (required)
          unit: ""                                            # optional, for labels
          values: [0, 0.1, 0.2, 0.3]                          # required: numbers, increasing
        faults:
          - {kind: loss, start_s: 20, end_s: 40, links: [...], params: {probability: $x}}
        verdict: {min_separation_m: 1.0}
Every string of the case's faults, set and verdict that holds `$x` has the value put in its place;
"$x" alone becomes the number, and a string that is then arithmetic of numbers (+ - * / and
parentheses, "20 + $x") becomes its value. `$x` outside a sweep case is refused. A fault entry
may list `vessels: [1, 2, 3, 4]` with `count: N` (a number or "$x", default all): it stands for
one entry per vessel (`vessel: k`, the other keys copied) for the first N vessels listed, in any
case. A fault the point's value makes empty is left out of that point (which is then the
baseline), but its window is still the one the point is judged on: end_s <= start_s, a count of
0, a `probability` of 0 (loss, duplicate, reorder) or a delay of 0 +- 0 ms. The envelope of a
sweep is its largest value that passed with every smaller value (envelope.json, envelope.md).

Figures of a case: min_separation_m, max_error_during_fault_m, max_error_after_fault_m,
max_error_after_convergence_m, recovery_time_s (last fault end to the error staying under
max_error_after_fault_m), detection_latency_s and back_to_nominal_s (worst watcher),
mode_timeline (modes.csv rows); obstacle_time_s (the shortest, over the watchers, span of
the fault with a silent neighbour kept as an obstacle); in namespaces, network_packets, network_dropped and
network_drop_ratio (nftables' counters on the faulted links, network.json); mission_left (transitions
with the reason "no mission" before the end), gateway_rejoins and truth_samples_missing (metrics.json);
transitions_per_vessel_per_s (the worst vessel's mode transitions in [first fault start, last fault
end], per second of that window; the whole run without faults); lost_vessels (a list of {vessel,
t_s, cause}). A non-finite (NaN) tracking error or distance is a figure of its own (NaN), never
taken as small: the rules on it fail.
"""

import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

from campaign_common import (CASE_KEYS, CLOCK_TOLERANCE_S, CLOCKS, DETECT_MODES, FAILSAFE_MARGIN_S,  # noqa: E402
                             FAILSAFE_THRUSTS, NETWORKS, NO_MISSION, PROBABILITY_KINDS, STATE_COLUMNS,
                             SWEEP_KEYS, SWEEP_VAR, TRAJECTORY_LOST_CAUSE, VERDICT_KEYS, WATCHDOG_MARGIN_S,
                             CampaignError, format_lost, value_text)
from campaign_sweep import arithmetic, empty_fault, expand_faults, substitute, sweep_point  # noqa: E402
from campaign_file import fault_window_records, fault_windows, load_campaign, write_case_scenario  # noqa: E402
from campaign_figures import (case_figures, lost_vessels, read_errors, read_modes,  # noqa: E402
                              transitions_rate)
from campaign_judge import LOST_RULE, failure_reasons, judge, run_completed  # noqa: E402
from campaign_report import (ENVELOPE_FIGURES, envelope_value_text, sweep_envelope,  # noqa: E402
                             write_envelope, write_verdicts)

__all__ = [
    "CASE_KEYS", "CLOCK_TOLERANCE_S", "CLOCKS", "DETECT_MODES", "FAILSAFE_MARGIN_S", "FAILSAFE_THRUSTS",
    "NETWORKS", "NO_MISSION", "PROBABILITY_KINDS", "STATE_COLUMNS", "SWEEP_KEYS", "SWEEP_VAR",
    "TRAJECTORY_LOST_CAUSE", "VERDICT_KEYS", "WATCHDOG_MARGIN_S", "CampaignError", "format_lost", "value_text",
    "arithmetic", "empty_fault", "expand_faults", "substitute", "sweep_point",
    "fault_window_records", "fault_windows", "load_campaign", "write_case_scenario",
    "case_figures", "lost_vessels", "read_errors", "read_modes", "transitions_rate",
    "LOST_RULE", "failure_reasons", "judge", "run_completed",
    "ENVELOPE_FIGURES", "envelope_value_text", "sweep_envelope", "write_envelope", "write_verdicts",
]
