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
