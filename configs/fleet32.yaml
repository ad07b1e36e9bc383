# 32 vessels in a 8 x 4 grid on the paper's Section IV reference, model, disturbance and gains,
# with the local potential of the paper's title: a vessel is repelled only by the vessels within
# sensing_radius_m (4 m, inside the 5 m spacing: nothing pulls a vessel off its slot, and a
# neighbour that comes closer than 4 m is pushed back). Run it with
#   tools/flotilla run configs/fleet32.yaml --out runs/fleet32 --clock lockstep
# Every key carries its unit; the format, ranges and errors are in common/config/README.md.
name: fleet32-grid
duration_s: 120.0

# Recorded trajectory: one trajectory.csv row per vessel every sample period.
output:
  sample_period_s: 0.5

# CyberShip II (Skjetne, Smogeli, Fossen 2004), the same model for every vessel. Each
# coefficient's unit follows from force (N) or moment (N m) = coefficient x its velocity product,
# e.g. X = x_absu_u_kg_per_m * |u| u.
vessel_model:
  mass_kg: 23.8
  yaw_inertia_kg_m2: 1.76
  x_g_m: 0.046
  # added mass
  x_udot_kg: -2.0
  y_vdot_kg: -10.0
  y_rdot_kg_m: 0.0
  n_vdot_kg_m: 0.0
  n_rdot_kg_m2: -1.0
  # surge damping
  x_u_kg_per_s: -0.72253
  x_absu_u_kg_per_m: -1.32742
  x_uuu_kg_s_per_m2: -5.86643
  # sway damping
  y_v_kg_per_s: -0.88965
  y_absv_v_kg_per_m: -36.47287
  y_absr_v_kg: -0.805
  y_r_kg_m_per_s: -7.250
  y_absv_r_kg: -0.845
  y_absr_r_kg_m: -3.450
  # yaw damping
  n_v_kg_m_per_s: 0.03130
  n_absv_v_kg: 3.95645
  n_absr_v_kg_m: 0.130
  n_r_kg_m2_per_s: -1.900
  n_absv_r_kg_m: 0.080
  n_absr_r_kg_m2: -0.750

# Earth-frame force along x, f_x(t) = sum of (bias_n + amplitude_n sin(frequency_radps t)),
# applied as tau_d = J^T(psi) [f_x, 0, 0]. Paper: f_x = 4 + 1.5 sin(0.2 t) N. At most 4 terms.
disturbance:
  earth_force_x_terms:
    - {bias_n: 4.0, amplitude_n: 1.5, frequency_radps: 0.2}

# The formation's path p_od(t) = origin + [speed t, amplitude sin(omega t)], heading along it.
reference:
  kind: sinusoid
  origin_m: [0.0, 0.0]
  speed_mps: 0.1414213562373095   # 0.1 sqrt(2)
  amplitude_m: 10.0
  angular_frequency_radps: 0.1

# Vessel ids are 1..N in this order. Offsets l_i form a parallelogram; all start at rest.
vessels:                            # 32 vessels: a 8 x 4 grid, 5 m apart, each starting 1 m off its slot
  - {offset_m: [-17.5, 7.5], initial_position_m: [-18.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [-12.5, 7.5], initial_position_m: [-13.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [-7.5, 7.5], initial_position_m: [-8.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [-2.5, 7.5], initial_position_m: [-3.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [2.5, 7.5], initial_position_m: [1.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [7.5, 7.5], initial_position_m: [6.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [12.5, 7.5], initial_position_m: [11.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [17.5, 7.5], initial_position_m: [16.5, 6.5], initial_heading_rad: 0.0}
  - {offset_m: [-17.5, 2.5], initial_position_m: [-18.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [-12.5, 2.5], initial_position_m: [-13.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [-7.5, 2.5], initial_position_m: [-8.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [-2.5, 2.5], initial_position_m: [-3.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [2.5, 2.5], initial_position_m: [1.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [7.5, 2.5], initial_position_m: [6.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [12.5, 2.5], initial_position_m: [11.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [17.5, 2.5], initial_position_m: [16.5, 1.5], initial_heading_rad: 0.0}
  - {offset_m: [-17.5, -2.5], initial_position_m: [-18.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [-12.5, -2.5], initial_position_m: [-13.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [-7.5, -2.5], initial_position_m: [-8.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [-2.5, -2.5], initial_position_m: [-3.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [2.5, -2.5], initial_position_m: [1.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [7.5, -2.5], initial_position_m: [6.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [12.5, -2.5], initial_position_m: [11.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [17.5, -2.5], initial_position_m: [16.5, -3.5], initial_heading_rad: 0.0}
  - {offset_m: [-17.5, -7.5], initial_position_m: [-18.5, -8.5], initial_heading_rad: 0.0}
  - {offset_m: [-12.5, -7.5], initial_position_m: [-13.5, -8.5], initial_heading_rad: 0.0}
  - {offset_m: [-7.5, -7.5], initial_position_m: [-8.5, -8.5], initial_heading_rad: 0.0}
  - {offset_m: [-2.5, -7.5], initial_position_m: [-3.5, -8.5], initial_heading_rad: 0.0}
  - {offset_m: [2.5, -7.5], initial_position_m: [1.5, -8.5], initial_heading_rad: 0.0}
  - {offset_m: [7.5, -7.5], initial_position_m: [6.5, -8.5], initial_heading_rad: 0.0}
  - {offset_m: [12.5, -7.5], initial_position_m: [11.5, -8.5], initial_heading_rad: 0.0}
  - {offset_m: [17.5, -7.5], initial_position_m: [16.5, -8.5], initial_heading_rad: 0.0}

# The control law (control-law.md section 3) with the paper's gains; three-element lists are
# [surge or x, sway or y, yaw or heading].
controller:
  k1_per_s: [25.0, 25.0, 25.0]      # K1
  w_n_s_per_m: [50.0, 50.0, 50.0]   # W
  k_sigma_n: [0.5, 0.5, 0.5]        # K_sigma
  gamma: 10.0                       # Gamma, dimensionless: one number for all 19, or a list of 19
  delta_per_s: 1.0
  sigma_form: body                  # body | faithful
  potential:
    kind: local                     # global | local (local also needs sensing_radius_m)
    sensing_radius_m: 4.0
    include_heading: false
  robust_term:
    enabled: true
    epsilon_w: 1.0
    alpha_per_s: 0.01
    gain_cap_enabled: true
    gain_cap: 1000.0                # dimensionless cap on e^(alpha t)
    chi_n: [5.5, 5.5, 0.0]          # disturbance bound: N, N, N m
  theta_hat_initial: zero           # zero | model (the true parameters)
  input_limits:                     # inputs beyond these are impossible and raise a fault
    max_speed_mps: 200.0
    max_yaw_rate_radps: 100.0
    max_abs_position_m: 1.0e6
    min_separation_m: 0.001

# The vessel computers: the same law, sampled at a fixed rate with tau held between ticks, and
# a bounded virtual control (control-law.md section 5).
firmware:
  control_rate_hz: 100.0
  virtual_control: bounded          # bounded | unbounded
  virtual_speed_limit:              # v_max of s(Psi) = v_max tanh(K1 Psi / v_max)
    x_mps: 0.5
    y_mps: 0.5
    heading_radps: 0.5
  realtime:                         # the control thread's real-time set-up (each falls back with a warning)
    lock_memory: true               # mlockall: each page locked when first touched, the program and the C/C++ runtime whole
    lock_all_pages: false           # true: every mapped page resident (libraries whole, as before; a baseline)
    fifo_priority: 80               # SCHED_FIFO 1..99; 0: normal scheduling
    comms_fifo_priority: 60         # Fast DDS's and the comms threads, below the control thread; 0: normal
    cpu: -1                         # pin the control thread to this CPU; -1: no pinning
    prefault_stack_kib: 256
    warmup_cycles: 100              # timing, allocations and page faults are counted after these

# The water: fixed-step RK4, a whole multiple of the control rate.
plant:
  step_hz: 1000.0
  actuator_watchdog_ms: 200.0       # a vessel silent this long gets zero thrust
  realtime: {lock_memory: true, fifo_priority: 70, comms_fifo_priority: 60, cpu: -1, prefault_stack_kib: 256}  # loop; DDS threads
  # sensor_noise: {seed: 1, position_std_m: 0.0, heading_std_rad: 0.0, velocity_std_mps: 0.0, yaw_rate_std_radps: 0.0}

# The fleet of processes (tools/flotilla run): DDS and the firmware's timeouts.
fleet:
  domain_id: 0
  transport: both                   # shm | udp | both (UDP discovery, SHM data; other vendors' tools read over UDP)
  telemetry_rate_hz: 5.0
  nav_timeout_ms: 100.0             # a neighbour unheard this long is lost: degraded
  neighbourhood: sensing            # sensing | all: hear only the vessels within sensing_radius_m + the margin
  neighbourhood_margin_m: 3.0       # (a filter in the middleware; firmware/README.md)
  sensor_timeout_ms: 50.0           # own sensor data older than this: failsafe, zero thrust
  lockstep_timeout_ms: 5000.0       # lockstep: the plant's longest wait for a tick (a vessel's for its neighbours: half)
  startup_timeout_s: 60.0           # launch to mission start, at most
  phase_lock: true                  # real time: each vessel's deadlines follow the plant's sensor stream
  phase_lock_lead_ms: -0.3          # and wake this long after the plant sends (negative: before; then wait for the sample)
  phase_lock_stagger_ms: 0.05       # vessel i wakes a further (i - 1) x 0.05 ms later, as the plant sends in turn
  max_sample_wait_ms: 2.0           # and waits at most this long for that sample if it is not in yet (0: never)

# Acceptance bounds on metrics.json; a run that misses one exits 1.
checks:
  fleet:
    min_pairwise_distance_m: {min: 3.0}
    max_pos_error_after_30s_m: {max: 0.05}
