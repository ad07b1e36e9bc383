# The survival envelope (tools/flotilla faults configs/campaigns/envelope.yaml --out DIR): the
# paper's scenario under one fault at a time, swept in strength, each point a real-time run of
# its own (DIR/<case>/x=<value>/). The verdict is the same for every point: no collision (1 m),
# no vessel lost (always judged), and the vessels back within 0.1 m of their slots within 30 s
# of the fault's end. DIR/envelope.md gives per sweep the largest value survived (that value and
# every smaller one passed) and the first failing value with the rule that failed; envelope.png
# draws it (tools/plots/plot_envelope.py compares two such folders). A value that makes the fault
# empty (probability 0, a window of no length, delay 0) is the baseline: no fault, the same
# windows judged. 22 points, about half an hour of real time.
name: envelope
scenario: ../paper.yaml
fault_seed: 1
cases:
  - name: plant_link_loss
    duration_s: 70
    sweep:
      parameter: loss probability on the plant's links (both ways)
      unit: ""
      values: [0.1, 0.2, 0.3, 0.4, 0.5]
    faults:
      # sensor samples to the vessels and their commands to the plant, lost with probability x
      # from 20 s (after the start-up transient) to 40 s; 30 s after it to recover
      - {kind: loss, start_s: 20, end_s: 40, links: [{from: plant, to: vessels}, {from: vessels, to: plant}],
         params: {probability: $x}}
    verdict: {min_separation_m: 1.0, max_error_after_fault_m: 0.1, recovery_within_s: 30}

  - name: thruster_axis_lost
    duration_s: 80
    sweep:
      parameter: sway thruster of vessel 1 lost for
      unit: s
      values: [2, 5, 10, 20]
    faults:
      # from 20 s for x seconds (x = 0: no fault, the baseline)
      - {kind: thruster_lost, vessel: 1, start_s: 20, end_s: "20 + $x", params: {axis: sway}}
    verdict: {min_separation_m: 1.0, max_error_after_fault_m: 0.1, recovery_within_s: 30}

  - name: vessels_restarting
    duration_s: 80
    sweep:
      parameter: vessels killed at once and restarted 5 s later
      unit: vessels
      values: [1, 2, 4]
    faults:
      # the first x of vessels 1..4 SIGKILLed at 30 s, started again at 35 s from their checkpoints
      - {kind: kill_vessel, vessels: [1, 2, 3, 4], count: $x, start_s: 30, end_s: 35}
    verdict: {min_separation_m: 1.0, max_error_after_fault_m: 0.1, recovery_within_s: 30}

  - name: vessel_link_delay
    duration_s: 70
    sweep:
      parameter: delay on every inter-vessel link
      unit: ms
      values: [50, 100, 300, 500]
    faults:
      # NavStates between the vessels held x ms (no jitter) from 20 s to 40 s
      - {kind: delay, start_s: 20, end_s: 40, links: [{from: vessels, to: vessels}], params: {delay_ms: $x, jitter_ms: 0}}
    verdict: {min_separation_m: 1.0, max_error_after_fault_m: 0.1, recovery_within_s: 30}
