# The default fault campaign (tools/flotilla faults configs/campaigns/default.yaml --out DIR):
# the paper's scenario with network, process and sensor faults, each with its
# verdict. One case runs in lockstep (simulated time); the last runs each process in its own
# network namespace (root; tools/netns/).
name: default
scenario: ../paper.yaml
fault_seed: 1
cases:
  - name: random_loss_20
    duration_s: 60
    faults:
      - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.2}}
    verdict: {min_separation_m: 3.0, converged_after_s: 30, max_error_after_convergence_m: 0.1}

  - name: bursty_loss_50_for_30s
    duration_s: 90
    faults:
      # Gilbert-Elliott: P(bad) = 0.1 / (0.1 + 0.1) = 0.5, every message lost in bad: 50 % loss,
      # in bursts of 10 messages on average
      - kind: bursty_loss
        start_s: 30
        end_s: 60
        links: [{from: vessels, to: vessels}]
        params: {p_good_to_bad: 0.1, p_bad_to_good: 0.1, loss_in_good: 0.0, loss_in_bad: 1.0}
    # hysteresis (fleet.nav_recovery_ms): 942 nominal/degraded transitions in these 30 s without it
    verdict: {min_separation_m: 2.0, max_error_after_fault_m: 0.05, recovery_within_s: 20,
              max_transitions_per_vessel_per_s: 1.0}

  - name: delay_50ms_jitter_20ms
    duration_s: 60
    faults:
      - {kind: delay, start_s: 0, links: [{from: vessels, to: vessels}], params: {delay_ms: 50, jitter_ms: 20}}
    verdict: {min_separation_m: 3.0, converged_after_s: 30, max_error_after_convergence_m: 0.1}

  - name: vessel_2_partitioned_10s
    duration_s: 50
    faults:
      - {kind: partition, start_s: 30, end_s: 40, isolate: vessel_2}
    verdict: {min_separation_m: 3.0, detect_within_s: 0.5, back_within_s: 1.0, watchers: [1, 3, 4]}

  - name: vessel_2_partitioned_10s_lockstep
    duration_s: 50
    clock: lockstep                    # the same case at simulated time: repeatable to the bit
    faults:
      - {kind: partition, start_s: 30, end_s: 40, isolate: vessel_2}
    verdict: {min_separation_m: 3.0, detect_within_s: 0.5, back_within_s: 1.0, watchers: [1, 3, 4],
              min_obstacle_time_s: 9}

  - name: vessel_3_killed_and_restarted
    duration_s: 90
    faults:
      - {kind: kill_vessel, vessel: 3, start_s: 40, end_s: 50}   # SIGKILL at 40 s, started again at 50 s
    verdict: {min_separation_m: 1.0, detect_within_s: 0.5, watchers: [1, 2, 4], watchdog_zeroes_vessel: 3,
              resumes_from_checkpoint: 3, max_error_after_fault_m: 0.1, recovery_within_s: 30,
              min_obstacle_time_s: 9}   # the others keep vessel 3 as an obstacle while it is silent

  - name: plant_frozen_1s
    duration_s: 40
    faults:
      - {kind: freeze_plant, start_s: 20, end_s: 21}           # SIGSTOP, SIGCONT
    verdict: {min_separation_m: 3.0, detect_mode: failsafe, detect_within_s: 0.5, back_within_s: 1.0}

  - name: plant_killed_and_restarted
    duration_s: 40
    faults:
      - {kind: kill_plant, start_s: 20, end_s: 23}   # SIGKILL at 20 s; started again at 23 s, from its checkpoint
    verdict: {min_separation_m: 3.0, detect_mode: failsafe, detect_within_s: 0.5, back_within_s: 1.0,
              plant_resumes_from_checkpoint: true}

  - name: vessel_1_sensor_dropout_1s
    duration_s: 40
    faults:
      - {kind: sensor_dropout, vessel: 1, start_s: 20, end_s: 21}  # the plant sends vessel 1 nothing
    verdict: {min_separation_m: 3.0, detect_mode: failsafe, detect_within_s: 0.5, back_within_s: 1.0, watchers: [1],
              failsafe_thrust: zero}

  - name: vessel_1_sensor_dropout_1s_holding
    duration_s: 40
    set: {fleet.sensor_stale_action: hold_last_command, fleet.hold_last_command_ms: 2000}
    faults:
      - {kind: sensor_dropout, vessel: 1, start_s: 20, end_s: 21}  # the same, with the hold failsafe
    verdict: {min_separation_m: 3.0, detect_mode: failsafe, detect_within_s: 0.5, back_within_s: 1.0, watchers: [1],
              failsafe_thrust: held}

  - name: gateway_unreachable_10s
    duration_s: 50
    faults:
      # the shore side cut off both ways: no formation command, telemetry or NavState gets through
      - {kind: partition, start_s: 20, end_s: 30, links: [{from: gateway, to: vessels}, {from: vessels, to: gateway}]}
    verdict: {min_separation_m: 3.0, converged_after_s: 21, max_error_after_convergence_m: 0.1}  # after the start-up ramp (20 s)

  - name: gateway_lost_10s
    duration_s: 50
    faults:
      # the shore side SIGKILLed at 20 s, restarted at 30 s: it rejoins from its journal
      - {kind: stop_gateway, start_s: 20, end_s: 30}
    verdict: {min_separation_m: 3.0, converged_after_s: 21, max_error_after_convergence_m: 0.1, keeps_mission: true,
              gateway_rejoins: 1}

  - name: random_loss_20_namespaces
    duration_s: 60
    network: namespaces                                      # one host per process, UDP on veth pairs
    faults:
      - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.2}}  # by nftables
    verdict: {min_separation_m: 3.0, converged_after_s: 30, max_error_after_convergence_m: 0.1,
              min_drop_ratio: 0.17, max_drop_ratio: 0.23}
