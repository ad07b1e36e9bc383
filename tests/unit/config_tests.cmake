# Tests of the configuration layer (common/config), included from tests/CMakeLists.txt.
include(GoogleTest)
add_executable(scenario_loader_test ${CMAKE_CURRENT_LIST_DIR}/scenario_loader_test.cpp)
target_link_libraries(scenario_loader_test PRIVATE flotilla_config GTest::gtest_main flotilla_warnings)
target_compile_definitions(scenario_loader_test PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(scenario_loader_test DISCOVERY_TIMEOUT 60)
