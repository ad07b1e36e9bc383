# The plant (README.md): the fleet's water, its DDS side, and the process around them.
#   flotilla_plant_simulation  no DDS: FleetPlant, its slice (PlantConfig), checkpoint, latency
#   flotilla_plant_comms       Fast DDS: the plant's participant, readers, writers, conversions
#   flotilla-plant             the process (app/): options, slice, loop, main()
add_library(flotilla_plant_simulation simulation/fleet_plant.cpp simulation/actuator_latency.cpp
  simulation/plant_checkpoint.cpp simulation/command_screen.cpp)
target_include_directories(flotilla_plant_simulation PUBLIC ${PROJECT_SOURCE_DIR})
# PlantConfig holds the timeline's plant entries (harness/fault_timeline.hpp, pure data).
target_link_libraries(flotilla_plant_simulation PUBLIC flotilla_model flotilla_fault_model
  PRIVATE flotilla_atomic_file flotilla_warnings)
# Handed only its slice, tested without DDS: keep the scenario, transport and logging out of it.
flotilla_forbid_links(flotilla_plant_simulation flotilla_config fastrtps fastcdr flotilla_msgs flotilla_dds
  yaml-cpp spdlog::spdlog spdlog)

add_library(flotilla_plant_comms comms/plant_comms.cpp comms/truth_replay_server.cpp)
target_include_directories(flotilla_plant_comms PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_plant_comms
  PUBLIC flotilla_plant_simulation flotilla_dds flotilla_msgs flotilla_fault_transport Threads::Threads
  PRIVATE spdlog::spdlog flotilla_warnings)
flotilla_forbid_links(flotilla_plant_comms flotilla_config yaml-cpp)

add_executable(flotilla-plant app/plant_main.cpp app/plant_loop.cpp app/command_intake.cpp)
target_link_libraries(flotilla-plant PRIVATE flotilla_plant_comms flotilla_plant_simulation flotilla_plant_faults
  flotilla_config flotilla_results flotilla_realtime spdlog::spdlog Threads::Threads flotilla_warnings)
set_target_properties(flotilla-plant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
