
# The fleet's water, without DDS (testable), and the plant process around it.
add_library(flotilla_plant_simulation simulation/fleet_plant.cpp simulation/actuator_latency.cpp
  simulation/plant_checkpoint.cpp)
target_include_directories(flotilla_plant_simulation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_plant_simulation PUBLIC flotilla_model flotilla_config PRIVATE flotilla_atomic_file flotilla_warnings)

add_executable(flotilla-plant app/plant_main.cpp)
target_link_libraries(flotilla-plant PRIVATE flotilla_plant_simulation flotilla_plant_faults flotilla_fault_transport flotilla_dds flotilla_config flotilla_results flotilla_realtime
  spdlog::spdlog Threads::Threads flotilla_warnings)
set_target_properties(flotilla-plant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
