# Closed-loop and command-line tests: the reproduction meeting the paper's figures, and the
# user-facing tools/flotilla with real files and real processes.

add_executable(reproduction_test system/reproduction_test.cpp)
target_link_libraries(reproduction_test PRIVATE flotilla_reproduction flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(reproduction_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(reproduction_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

find_program(FLOTILLA_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME flotilla_cli_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/cli_test.py)
set_tests_properties(flotilla_cli_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 300)

# The launcher package (tools/launcher/) without a fleet: the gateway's status-channel reader fed
# a file written in pieces, the mission clock and process-fault timeline, the fleet constants.
add_test(NAME flotilla_launcher_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/launcher_test.py)
set_tests_properties(flotilla_launcher_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 120)

# The fleet of processes (plant, vessels, gateway over DDS on loopback) through `tools/flotilla
# run`. Fleets need both cores, so these run alone.
add_test(NAME flotilla_fleet_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/fleet_test.py)
set_tests_properties(flotilla_fleet_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 1800
  RUN_SERIAL TRUE)

# flotilla-wire-injector: bad samples (NaN, wrong ids, bad stamps, impossible values) on the
# vessels' NavState and SensorState topics, each one the vessels' validation must reject.
add_executable(flotilla-wire-injector system/wire_injector.cpp)
target_link_libraries(flotilla-wire-injector PRIVATE flotilla_dds flotilla_sample_validation flotilla_warnings)
set_target_properties(flotilla-wire-injector PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# flotilla-attacker: a participant that attacks a running fleet (listen, forged FormationCommand
# and NavState, writers that access control must refuse, the forgeries of issue 12 item 2).
add_executable(flotilla-attacker system/attacker_main.cpp system/attacker_support.cpp system/attacker_listen.cpp
  system/attacker_forge.cpp system/attacker_forgeries.cpp)
target_link_libraries(flotilla-attacker PRIVATE flotilla_dds flotilla_warnings)
set_target_properties(flotilla-attacker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Attacks on real fleets (tools/flotilla run): forged FormationCommand and NavState succeed on an
# open fleet (Fast DDS and, installed by the test, Cyclone DDS); on a secured one the attackers
# see and change nothing and a vessel's credentials are refused other writers; the forgeries
# rejected and counted, the lockstep trajectory unchanged. Exit 77: a case skipped.
add_test(NAME flotilla_attack_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/attack_test.py)
set_tests_properties(flotilla_attack_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 900
  SKIP_RETURN_CODE 77
  RUN_SERIAL TRUE)

# DDS Security: the fleet's keys checked with openssl, refused identities reported in one line,
# a secured run's keys and processes, the ping-pong's own identities, the usage errors.
add_test(NAME flotilla_security_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/security_test.py)
set_tests_properties(flotilla_security_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 600
  RUN_SERIAL TRUE)

# tools/security/protection_cost.py in brief: security off and the default governance measured by
# the DDS ping-pong (1 s each on UDP), both answered; bad arguments refused.
add_test(NAME flotilla_security_bench_smoke
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/security_bench_smoke.py)
set_tests_properties(flotilla_security_bench_smoke PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 300)

# A fleet under that injection (lockstep and real time), started process by process: every bad
# sample rejected and counted, the lockstep trajectory equal to the offline reproduction.
add_test(NAME flotilla_wire_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/wire_test.py)
set_tests_properties(flotilla_wire_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 300
  RUN_SERIAL TRUE)

# tools/flotilla timing: the HIL-style report of a real fleet run (10 s real time with cyclictest
# and the DDS ping-pong, 5 s lockstep, 4 s under CPU load) and the report builder on known inputs.
add_test(NAME flotilla_timing_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/timing_test.py)
set_tests_properties(flotilla_timing_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 600
  RUN_SERIAL TRUE)

# The timing report's attribution of overruns and late wake-ups to the baselines' stalls, on
# synthetic inputs (no fleet).
add_test(NAME flotilla_timing_attribution_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/timing_attribution_test.py)
set_tests_properties(flotilla_timing_attribution_test PROPERTIES
  ENVIRONMENT "FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 60)

# Network faults from a scenario's timeline on a real-time fleet: 20% loss on every vessel link
# and vessel 2 partitioned for 6 s; detection, recovery and the formation asserted. It takes 280 s
# on a quiet machine; here it took 597 s, then ran past 600 s, under 8-28 % CPU steal: a limit,
# not a speed check.
add_test(NAME flotilla_fault_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/fault_test.py)
set_tests_properties(flotilla_fault_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 1200
  RUN_SERIAL TRUE)

# tools/flotilla faults without a fleet: sweeps ($x substitution, vessels/count expansion, empty
# faults left out), the survival envelope, the transition-rate and lost-vessel figures on
# synthetic run folders, bad sweeps refused, --check on configs/campaigns/envelope.yaml.
add_test(NAME flotilla_campaign_sweep_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/campaign_sweep_test.py)
set_tests_properties(flotilla_campaign_sweep_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 300)

# The fleet on separate network hosts (fleet.network: namespaces): one network namespace per
# process, then two vessels a host, veth pairs to a bridge, loss and a partition by nftables on
# the real packets (inside a host too); no namespace left after a run, an interrupted run or a
# refused one. Skipped without root (exit 77,
# shown by ctest as skipped, not passed); with CI=true, as root with `ip`, it fails instead.
add_test(NAME flotilla_netns_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/netns_test.py)
set_tests_properties(flotilla_netns_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  SKIP_RETURN_CODE 77
  TIMEOUT 600
  RUN_SERIAL TRUE)

# Discovery through the fleet's two discovery servers (fleet.discovery: server): a 16-vessel
# lockstep run on loopback (servers bound to 127.0.0.1, stopped cleanly), the discovery report of
# simple against server in network namespaces (packets counted by nftables), the three runs'
# trajectories equal to the bit; servers with security on refused.
add_test(NAME flotilla_discovery_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/discovery_test.py)
set_tests_properties(flotilla_discovery_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  SKIP_RETURN_CODE 77
  TIMEOUT 600
  RUN_SERIAL TRUE)

# Static checks of the source tree (tools/lint/): the include graph against the layering rules,
# the size limits (400 lines a file, 60 a function, unless a README lists a reasoned exception),
# and the checkers' own self-test on planted violations (so that the two checks can fail).
add_test(NAME layering_rules
  COMMAND ${FLOTILLA_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/lint/check_layering.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME size_limits
  COMMAND ${FLOTILLA_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/lint/check_sizes.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME lint_self_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/lint_test.py)
set_tests_properties(layering_rules size_limits lint_self_test PROPERTIES
  ENVIRONMENT "FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 120)

# A vessel built with -DFLOTILLA_HARNESS=OFF (in build-flight/, next to this build): no harness
# symbol in it, the lockstep clock refused, the paper's scenario flown in real time.
add_test(NAME flotilla_flight_build_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/flight_build_test.py)
set_tests_properties(flotilla_flight_build_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 1200
  RUN_SERIAL TRUE)

# The unit tests (every tests/unit program) built with -DFLOTILLA_SANITIZE=ON (UBSan and ASan) in
# build-sanitize/, next to this build, and run: any sanitizer report fails. Not registered in the
# sanitized build itself.
if(NOT FLOTILLA_SANITIZE)
  add_test(NAME flotilla_sanitizer_test
    COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/sanitizer_test.py)
  set_tests_properties(flotilla_sanitizer_test PROPERTIES
    ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 1200
    RUN_SERIAL TRUE)
endif()

# The control core on a bare-metal Cortex-M7 in QEMU (port/cortex-m7): toolchain and emulator
# installed by the test if missing, a fleet record replayed bit for bit, the footprint report.
add_test(NAME flotilla_port_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/port_test.py)
set_tests_properties(flotilla_port_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 2400
  RUN_SERIAL TRUE)

# The gateway's MCAP recording of a paper run, read back by Foxglove's npm packages (installed by
# the test from tests/system/mcap_reader/package-lock.json): every message, schema and channel,
# the counts per topic, the decoded truth equal to trajectory.csv.
add_test(NAME flotilla_mcap_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/mcap_test.py)
set_tests_properties(flotilla_mcap_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 900
  RUN_SERIAL TRUE)

# NMEA 0183 and AIS from the gateway (--nmea), decoded by Debian's gpsd (installed by the test)
# and compared with the truth within each format's resolution; the TCP server's stream.
add_test(NAME flotilla_nmea_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/nmea_test.py)
set_tests_properties(flotilla_nmea_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 900
  RUN_SERIAL TRUE)

# The web view in headless chromium (installed by the test) during a real partitioned run and on
# the finished run with its slider: vessels where the truth is, modes, plots, no console errors.
add_test(NAME flotilla_view_test
  COMMAND ${FLOTILLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/system/view_test.py)
set_tests_properties(flotilla_view_test PROPERTIES
  ENVIRONMENT "FLOTILLA_BIN_DIR=${PROJECT_BINARY_DIR}/bin;FLOTILLA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  TIMEOUT 900
  RUN_SERIAL TRUE)
