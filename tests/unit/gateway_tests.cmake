# Tests of the gateway (gateway/), included from tests/CMakeLists.txt: the recording layer (pure,
# no DDS) and its journal, the FormationCommand it builds, its command line (exit 2 before any DDS),
# its status formats (the human line, the --status-out JSON lines) and its slice of the scenario.
# Each test is named gateway.<Suite>.<Test>: `ctest -R gateway` runs all of them.
include(GoogleTest)

add_executable(gateway_recording_test ${CMAKE_CURRENT_LIST_DIR}/gateway_recording_test.cpp)
target_link_libraries(gateway_recording_test PRIVATE flotilla_gateway_recording flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_recording_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_recording_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

add_executable(gateway_telemetry_log_test ${CMAKE_CURRENT_LIST_DIR}/gateway_telemetry_log_test.cpp)
target_link_libraries(gateway_telemetry_log_test PRIVATE flotilla_gateway_recording GTest::gtest_main flotilla_warnings)
gtest_discover_tests(gateway_telemetry_log_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

add_executable(gateway_journal_test ${CMAKE_CURRENT_LIST_DIR}/gateway_journal_test.cpp)
target_link_libraries(gateway_journal_test PRIVATE flotilla_gateway_recording flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_journal_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_journal_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

add_executable(gateway_formation_command_test ${CMAKE_CURRENT_LIST_DIR}/gateway_formation_command_test.cpp)
target_link_libraries(gateway_formation_command_test PRIVATE flotilla_gateway_comms flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_formation_command_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_formation_command_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

add_executable(gateway_cli_test ${CMAKE_CURRENT_LIST_DIR}/gateway_cli_test.cpp)
target_link_libraries(gateway_cli_test PRIVATE GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_cli_test PRIVATE
  FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLOTILLA_GATEWAY_BIN="$<TARGET_FILE:flotilla-gateway>")
add_dependencies(gateway_cli_test flotilla-gateway)
gtest_discover_tests(gateway_cli_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

add_executable(gateway_status_test ${CMAKE_CURRENT_LIST_DIR}/gateway_status_test.cpp)
target_link_libraries(gateway_status_test PRIVATE flotilla_gateway_recording flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_status_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_status_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

add_executable(truth_gap_filler_test ${CMAKE_CURRENT_LIST_DIR}/truth_gap_filler_test.cpp)
target_link_libraries(truth_gap_filler_test PRIVATE flotilla_gateway_recording GTest::gtest_main flotilla_warnings)
gtest_discover_tests(truth_gap_filler_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

# common/mcap: the MCAP writer's frame (the whole file is read by Foxglove's reader in mcap_test.py).
find_package(zstd CONFIG REQUIRED)
add_executable(mcap_writer_test ${CMAKE_CURRENT_LIST_DIR}/mcap_writer_test.cpp)
target_link_libraries(mcap_writer_test PRIVATE flotilla_mcap flotilla_atomic_file zstd::libzstd_shared GTest::gtest_main
                      flotilla_warnings)
gtest_discover_tests(mcap_writer_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

add_executable(gateway_nmea_test ${CMAKE_CURRENT_LIST_DIR}/gateway_nmea_test.cpp)
target_link_libraries(gateway_nmea_test PRIVATE flotilla_gateway_nmea GTest::gtest_main flotilla_warnings)
gtest_discover_tests(gateway_nmea_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)

find_package(nlohmann_json 3 REQUIRED)
add_executable(gateway_view_test ${CMAKE_CURRENT_LIST_DIR}/gateway_view_test.cpp)
target_link_libraries(gateway_view_test PRIVATE flotilla_gateway_view flotilla_config nlohmann_json::nlohmann_json
                      GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_view_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_view_test TEST_PREFIX "gateway." DISCOVERY_TIMEOUT 60)
