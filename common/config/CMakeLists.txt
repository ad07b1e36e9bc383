# The configuration layer: scenario files (YAML) to validated Scenario structs. yaml-cpp stays
# private to this target; it must not reach the pure libraries (checked at top level).
add_library(flotilla_config STATIC
  scenario_loader.cpp
  process_options.cpp
)
target_include_directories(flotilla_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_config
  PUBLIC flotilla_control flotilla_model flotilla_fault_model  # the scenario holds the harness's fault timeline (pure)
  PRIVATE yaml-cpp flotilla_warnings)
