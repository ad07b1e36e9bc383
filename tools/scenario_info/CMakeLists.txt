# flotilla-scenario-info: loads and validates a scenario once and prints its launch facts as JSON.
# `tools/flotilla run` calls it before it starts any process of the fleet.
add_executable(flotilla-scenario-info scenario_info_main.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(flotilla-scenario-info PRIVATE flotilla_config nlohmann_json::nlohmann_json flotilla_warnings)
set_target_properties(flotilla-scenario-info PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
