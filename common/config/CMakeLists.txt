# The configuration layer: scenario files (YAML) to validated Scenario structs. yaml-cpp stays
# private to this target; it must not reach the pure libraries (checked at top level).
add_library(flotilla_config STATIC
  scenario_loader.cpp
  process_options.cpp
  network_fault_schedule.cpp
  lockstep_link_faults.cpp)
target_include_directories(flotilla_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_config
  PUBLIC flotilla_control flotilla_model flotilla_link_faults  # the fault timeline holds LinkFaultSpecs (pure)
  PRIVATE yaml-cpp flotilla_warnings)
