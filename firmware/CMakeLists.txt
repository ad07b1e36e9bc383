add_subdirectory(control)

# The executive: the control step (modes, neighbour ageing, failsafes) and its tick record. Pure
# like the law (it builds for the Cortex-M7, port/cortex-m7): no DDS, yaml-cpp, spdlog, threads.
add_library(flotilla_executive executive/vessel_executive.cpp executive/tick_record.cpp)
target_include_directories(flotilla_executive PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_executive PUBLIC flotilla_control PRIVATE flotilla_warnings)

# The control thread's fixed-rate loop and its mailboxes (POSIX real-time set-up).
add_library(flotilla_control_loop executive/control_loop.cpp)
target_include_directories(flotilla_control_loop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_control_loop PUBLIC flotilla_executive flotilla_realtime flotilla_allocation_counter
  Threads::Threads PRIVATE flotilla_warnings)

# Comms: validation (pure) and the vessel's DDS side.
add_library(flotilla_sample_validation comms/sample_validation.cpp)
target_include_directories(flotilla_sample_validation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_sample_validation PUBLIC flotilla_control PRIVATE flotilla_warnings)

# The vessel's checkpoint of Theta_hat on disk (atomic write, checked read; POSIX only).
add_library(flotilla_checkpoint storage/checkpoint.cpp)
target_include_directories(flotilla_checkpoint PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_checkpoint PUBLIC flotilla_model PRIVATE flotilla_atomic_file flotilla_warnings)

# The writer thread of the tick record and the checkpoints (POSIX files).
add_library(flotilla_durable_writer storage/durable_writer.cpp)
target_include_directories(flotilla_durable_writer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_durable_writer PUBLIC flotilla_control_loop flotilla_checkpoint PRIVATE flotilla_warnings)

# The vessel's DDS side. The simulation harness reaches it only through comms/vessel_harness.hpp.
add_library(flotilla_vessel_comms comms/vessel_comms.cpp comms/vessel_comms_transmit.cpp comms/message_conversion.cpp comms/nearby_nav_filter.cpp)
target_include_directories(flotilla_vessel_comms PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_vessel_comms
  PUBLIC flotilla_control_loop flotilla_sample_validation flotilla_durable_writer flotilla_dds
  PRIVATE spdlog::spdlog flotilla_warnings)

# The vessel process. With FLOTILLA_HARNESS=OFF (a vessel for a ship, not a simulator) it links
# nothing of harness/: app/harness_absent.cpp stands in for app/harness_link.cpp.
if(FLOTILLA_HARNESS)
  add_library(flotilla_vessel_harness_link STATIC app/harness_link.cpp)
  target_link_libraries(flotilla_vessel_harness_link PUBLIC flotilla_vessel_harness flotilla_config PRIVATE flotilla_warnings)
else()
  add_library(flotilla_vessel_harness_link STATIC app/harness_absent.cpp)
  target_link_libraries(flotilla_vessel_harness_link PUBLIC flotilla_config flotilla_dds PRIVATE flotilla_warnings)
endif()
target_include_directories(flotilla_vessel_harness_link PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(flotilla-vessel app/vessel_main.cpp app/vessel_timing_report.cpp)
target_link_libraries(flotilla-vessel PRIVATE flotilla_vessel_comms flotilla_vessel_harness_link flotilla_config
  flotilla_results spdlog::spdlog Threads::Threads flotilla_warnings)
set_target_properties(flotilla-vessel PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
