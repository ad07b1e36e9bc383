# The Section IV scenario of Ghommam, Saad, Mnif, "Robust Adaptive Formation Control of Fully
# Actuated Marine Vessels Using Local Potential Functions", ICRA 2010 (control-law.md section 4).
# Every key carries its unit; the format, ranges and errors are in common/config/README.md.
name: paper-section-iv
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

# Vessel ids are 1..N in this order. Offsets l_i form a parallelogram; all start at rest. mmsi and
# name: the AIS identity the shore side gives chart plotters (--nmea; default 200000000 + id).
vessels:
  - {offset_m: [3.0, 2.0], initial_position_m: [1.0, 1.0], initial_heading_rad: 0.0, mmsi: 257999001, name: CS2 ALPHA}
  - {offset_m: [1.0, -2.0], initial_position_m: [2.0, -3.0], initial_heading_rad: 0.0, mmsi: 257999002, name: CS2 BRAVO}
  - {offset_m: [-3.0, -2.0], initial_position_m: [-2.0, -4.0], initial_heading_rad: 0.0, mmsi: 257999003, name: CS2 CHARLIE}
  - {offset_m: [-1.0, 2.0], initial_position_m: [-3.0, 1.0], initial_heading_rad: 0.0, mmsi: 257999004, name: CS2 DELTA}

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
    kind: global                    # global | local (local also needs sensing_radius_m)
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
    comms_cpu: -1                   # pin Fast DDS's and the comms threads to this CPU; -1: no pinning
    prefault_stack_kib: 256
    warmup_cycles: 100              # timing, allocations and page faults are counted after these
  # Real actuators (control-law.md section 6, firmware/README.md): the law saturates its tau to
  # plant.actuators; its adaptation does not wind up; every (re-)entry ramps in from where it is.
  adaptation:
    theta_hat_max_norm: 120.0       # projection onto |Theta_hat| <= 120 (about 2 x |Theta| of the model, 57.2; the formed run stays below 8.1); 0: off
    freeze_when_saturated: true     # no adaptation on a step whose tau was saturated
  reentry:                          # start, restart, leaving failsafe: a reference shaped from where the vessel is
    enabled: true
    max_speed_mps: 0.5              # the ramp's own speed and acceleration at most
    max_accel_mps2: 0.1
    max_yaw_rate_radps: 0.5
    max_yaw_accel_radps2: 0.5
    min_duration_s: 1.0
    max_duration_s: 20.0
  checkpoint_max_age_s: 30.0        # a restarted vessel's Theta_hat checkpoint older than this is not used
  record_ticks: true                # each vessel records its executive's inputs and outputs (tools/flotilla replay)
  timing_budget:                    # what tools/flotilla timing judges a real-time run against
    wakeup_p99_vs_cyclictest: 1.5   # each vessel's wake-up p99 <= 1.5 x cyclictest's p99 (same run)
    sensor_to_actuator_p99_periods: 1.0   # p99 <= one control period
    sensor_to_actuator_p50_vs_dds: 2.0    # p50 <= 2 x (bare DDS round trip p50 + compute p50)
    max_overruns: 0
    max_allocations: 0              # per control thread, after warm-up
    max_page_faults: 0              # per control thread, after warm-up

# The water: fixed-step RK4, a whole multiple of the control rate.
plant:
  step_hz: 1000.0
  actuator_watchdog_ms: 200.0       # a vessel silent this long gets zero thrust
  realtime: {lock_memory: true, fifo_priority: 70, comms_fifo_priority: 60, cpu: -1, prefault_stack_kib: 256}  # loop; DDS threads
  # CyberShip II's thrusters: about twice the largest |tau| of the formed run (7.8 N surge, 9.6 N
  # sway, 2.4 N m yaw for t >= 10 s), 10-15 N above the 4-5.5 N disturbance. enabled: false gives
  # unbounded actuators (the paper's assumption; the continuous reproduction always has them).
  actuators:
    enabled: true
    max_abs: [20.0, 20.0, 5.0]      # surge N, sway N, yaw N m
    max_rate_per_s: [0.0, 0.0, 0.0] # N/s, N/s, N m/s; 0: no rate limit
  state_bounds:                     # a vessel that would leave these (or go non-finite) is lost, held, reported
    max_speed_mps: 10.0
    max_yaw_rate_radps: 10.0
    max_abs_position_m: 1.0e5
  # sensor_noise: {seed: 1, position_std_m: 0.0, heading_std_rad: 0.0, velocity_std_mps: 0.0, yaw_rate_std_radps: 0.0}

# The fleet of processes (tools/flotilla run): DDS and the firmware's timeouts.
fleet:
  domain_id: 0
  transport: both                   # shm | udp | both (UDP discovery, SHM data; other vendors' tools read over UDP)
  security: on                      # DDS Security: PKI-DH, per-vessel permissions, AES-GCM (tools/security/README.md)
  # keys_dir: keys/                 # the fleet's keys; without it tools/flotilla makes them in RUN_DIR/keys
  telemetry_rate_hz: 5.0
  nav_timeout_ms: 100.0             # a neighbour unheard this long is lost: degraded
  sensor_timeout_ms: 50.0           # own sensor data older than this: failsafe, zero thrust
  sensor_recovery_ms: 200.0         # and back only once it has been fresh this long (hysteresis)
  nav_recovery_ms: 500.0            # a lost neighbour counts again once heard this long
  lockstep_timeout_ms: 5000.0       # lockstep: the plant's longest wait for a tick (a vessel's for its neighbours: half)
  startup_timeout_s: 30.0           # launch to mission start, at most
  phase_lock: true                  # real time: each vessel's deadlines follow the plant's sensor stream
  phase_lock_lead_ms: -0.3          # and wake this long after the plant sends (negative: before; then wait for the sample)
  phase_lock_stagger_ms: 0.1        # vessel i wakes a further (i - 1) x 0.1 ms later, as the plant sends in turn
  max_sample_wait_ms: 2.0           # and waits at most this long for that sample if it is not in yet (0: never)

# The shore side: its web view, and chart plotters (tools/flotilla run --view, --nmea;
# gateway/README.md). The local frame's x is north, y east; its origin is put in Trondheimsfjorden, off NTNU,
# the home of CyberShip II.
shore:
  view_port: 8090                   # the live web view, http://127.0.0.1:8090/ (tools/flotilla run --view)
  geodetic_origin: {latitude_deg: 63.4400, longitude_deg: 10.4000}
  nmea:
    udp_port: 10110                 # sentences to 127.0.0.1:10110, one a datagram
    tcp_port: 0                     # and to the clients of a TCP server on 127.0.0.1 (0: none)
    own_ship: 1                     # the vessel whose GGA, RMC, HDT and VTG are sent
    gps_period_s: 1.0
    ais_position_period_s: 2.0      # AIS message 1 of every vessel (ITU-R M.1371: 2 s at 14-23 kn, 10 s slower)
    ais_static_period_s: 30.0       # AIS message 5 (ITU: 6 min), and at each vessel's first report

# Acceptance bounds on metrics.json; a run that misses one exits 1.
checks:
  continuous:
    min_pairwise_distance_m: {min: 3.5}
    max_pos_error_after_10s_m: {max: 0.10}
    max_pos_error_after_60s_m: {max: 0.07}
    max_heading_error_after_10s_rad: {max: 0.15}
    final_pos_error_m: {max: 0.02}
    max_formation_error_after_10s_m: {max: 0.10}
    final_distances_from_vessel1_m: {target: [4.472, 7.211, 4.000], tolerance: 0.05}
    lyapunov_max_increase_relative: {max: 1.0e-6}
  sampled:
    min_pairwise_distance_m: {min: 3.5}
    max_pos_error_after_30s_m: {max: 0.02}
  fleet:
    min_pairwise_distance_m: {min: 3.5}
    max_pos_error_after_30s_m: {max: 0.05}

# Faults injected on purpose (common/config/README.md, "Faults"). The paper's scenario has none;
# an example timeline, in mission seconds (t = 0 at mission start; active on [start_s, end_s),
# without end_s to the end of the run):
# faults:
#   - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 0.2}}
#   - kind: bursty_loss
#     start_s: 20
#     end_s: 50
#     links: [{from: vessels, to: vessels}]
#     params: {p_good_to_bad: 0.05, p_bad_to_good: 0.1, loss_in_good: 0.0, loss_in_bad: 1.0}
#   - {kind: partition, start_s: 60, end_s: 70, isolate: vessel_2}        # from the other vessels
#   - {kind: kill_vessel, vessel: 3, start_s: 40, end_s: 50}              # SIGKILL, restart at 50 s
#   - {kind: freeze_plant, start_s: 80, end_s: 81}                        # SIGSTOP, SIGCONT
#   - {kind: thruster_limit, vessel: 1, start_s: 90, end_s: 100, params: {axis: yaw, max_abs_nm: 0.5}}
