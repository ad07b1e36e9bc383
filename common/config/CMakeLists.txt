# The configuration layer: scenario files (YAML) to validated Scenario structs. yaml-cpp stays
# private to this target; it must not reach the pure libraries (checked at top level).
add_library(flotilla_config STATIC
  scenario_loader.cpp  # the top: file, overrides, the sections in order (README.md "Files")
  yaml_reader.cpp
  load_model.cpp
  load_mission.cpp
  load_controller.cpp
  load_plant.cpp
  load_fleet.cpp
  load_shore.cpp
  load_faults.cpp
  load_checks.cpp
  process_options.cpp
  vessel_slice.cpp
  plant_slice.cpp  # the plant's slice (plant/simulation/plant_config.hpp)
  gateway_slice.cpp  # the gateway's slice (gateway/app/gateway_config.hpp)
)
target_include_directories(flotilla_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_config
  PUBLIC flotilla_control flotilla_model flotilla_fault_model  # the scenario holds the harness's fault timeline (pure)
  PRIVATE yaml-cpp flotilla_warnings)
