# The simulation harness (README.md): what a simulator does to a fleet that a ship's network and
# sensors would do to it. Everything here is outside the vessel's firmware; a vessel reaches it
# only through firmware/comms/vessel_harness.hpp, and a build with -DFLOTILLA_HARNESS=OFF links
# none of it into flotilla-vessel.

# The fault model, pure (no Fast DDS, no yaml-cpp, no spdlog): the scenario's fault timeline, the
# per-link fault model and table, the schedules at wall and at simulated time.
add_library(flotilla_fault_model
  link_faults.cpp fault_table.cpp network_fault_schedule.cpp lockstep_link_faults.cpp fault_record.cpp)
target_include_directories(flotilla_fault_model PUBLIC ${PROJECT_SOURCE_DIR})
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(flotilla_fault_model PRIVATE nlohmann_json::nlohmann_json flotilla_warnings)
flotilla_forbid_links(flotilla_fault_model fastrtps fastcdr yaml-cpp spdlog::spdlog spdlog)

# Sensor and actuator faults, applied by the plant (pure, on the vessel model).
add_library(flotilla_plant_faults sensor_actuator_faults.cpp)
target_include_directories(flotilla_plant_faults PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_plant_faults PUBLIC flotilla_fault_model flotilla_model PRIVATE flotilla_warnings)

# A vessel's side of the harness (firmware/comms/vessel_harness.hpp): the fault transport's
# schedule and the lockstep tick gate.
add_library(flotilla_vessel_harness vessel_harness.cpp lockstep_gate.cpp)
target_include_directories(flotilla_vessel_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_vessel_harness PUBLIC flotilla_fault_transport flotilla_control_loop flotilla_msgs
                      PRIVATE spdlog::spdlog flotilla_warnings)

# The Fast DDS transport that applies the link faults (UDP, through the participant's hook).
add_library(flotilla_fault_transport fault_transport.cpp)
target_include_directories(flotilla_fault_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_fault_transport PUBLIC flotilla_fault_model flotilla_dds fastrtps Threads::Threads
                      PRIVATE flotilla_warnings)
