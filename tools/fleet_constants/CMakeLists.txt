# flotilla-fleet-constants: common/fleet_capacity.hpp as JSON for the Python side. Every build of
# the program writes ${PROJECT_BINARY_DIR}/bin/fleet_constants.json (POST_BUILD), which
# tools/launcher/fleet_constants.py reads.
add_executable(flotilla-fleet-constants fleet_constants_main.cpp)
target_include_directories(flotilla-fleet-constants PRIVATE ${PROJECT_SOURCE_DIR})
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(flotilla-fleet-constants PRIVATE nlohmann_json::nlohmann_json flotilla_warnings)
set_target_properties(flotilla-fleet-constants PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_custom_command(TARGET flotilla-fleet-constants POST_BUILD
  COMMAND $<TARGET_FILE:flotilla-fleet-constants> ${PROJECT_BINARY_DIR}/bin/fleet_constants.json
  COMMENT "fleet_constants.json from common/fleet_capacity.hpp"
  VERBATIM)
