# Tests of the gateway (gateway/), included from tests/CMakeLists.txt: the recording layer (pure,
# no DDS) and its journal, the FormationCommand it builds, and its command line (exit 2 before any DDS).
include(GoogleTest)

add_executable(gateway_recording_test ${CMAKE_CURRENT_LIST_DIR}/gateway_recording_test.cpp)
target_link_libraries(gateway_recording_test PRIVATE flotilla_gateway_recording flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_recording_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_recording_test DISCOVERY_TIMEOUT 60)

add_executable(gateway_journal_test ${CMAKE_CURRENT_LIST_DIR}/gateway_journal_test.cpp)
target_link_libraries(gateway_journal_test PRIVATE flotilla_gateway_recording flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_journal_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_journal_test DISCOVERY_TIMEOUT 60)

add_executable(gateway_formation_command_test ${CMAKE_CURRENT_LIST_DIR}/gateway_formation_command_test.cpp)
target_link_libraries(gateway_formation_command_test PRIVATE flotilla_gateway_comms flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_formation_command_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gateway_formation_command_test DISCOVERY_TIMEOUT 60)

add_executable(gateway_cli_test ${CMAKE_CURRENT_LIST_DIR}/gateway_cli_test.cpp)
target_link_libraries(gateway_cli_test PRIVATE GTest::gtest_main flotilla_warnings)
target_compile_definitions(gateway_cli_test PRIVATE
  FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLOTILLA_GATEWAY_BIN="$<TARGET_FILE:flotilla-gateway>")
add_dependencies(gateway_cli_test flotilla-gateway)
gtest_discover_tests(gateway_cli_test DISCOVERY_TIMEOUT 60)
