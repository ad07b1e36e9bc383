add_subdirectory(control)

# The executive: the control thread's step and loop, mailboxes. No DDS, yaml-cpp or spdlog.
add_library(flotilla_executive executive/vessel_executive.cpp executive/control_loop.cpp)
target_include_directories(flotilla_executive PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_executive PUBLIC flotilla_control flotilla_realtime flotilla_allocation_counter Threads::Threads
  PRIVATE flotilla_warnings)

# Comms: validation (pure) and the vessel's DDS side.
add_library(flotilla_sample_validation comms/sample_validation.cpp)
target_include_directories(flotilla_sample_validation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_sample_validation PUBLIC flotilla_control PRIVATE flotilla_warnings)

# The vessel's checkpoint of Theta_hat on disk (atomic write, checked read; POSIX only).
add_library(flotilla_checkpoint comms/checkpoint.cpp)
target_include_directories(flotilla_checkpoint PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_checkpoint PUBLIC flotilla_model PRIVATE flotilla_atomic_file flotilla_warnings)

add_library(flotilla_vessel_comms comms/vessel_comms.cpp)
target_include_directories(flotilla_vessel_comms PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_vessel_comms
  PUBLIC flotilla_executive flotilla_sample_validation flotilla_checkpoint flotilla_dds flotilla_config flotilla_fault_transport
  PRIVATE spdlog::spdlog flotilla_warnings)

add_executable(flotilla-vessel app/vessel_main.cpp)
target_link_libraries(flotilla-vessel PRIVATE flotilla_vessel_comms flotilla_executive flotilla_config flotilla_results
  spdlog::spdlog Threads::Threads flotilla_warnings)
set_target_properties(flotilla-vessel PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
