add_subdirectory(config)
add_subdirectory(results)

# Per-thread allocation counting (replaces operator new and malloc in the program that links it).
# An OBJECT library so the replacements are always linked in.
add_library(flotilla_allocation_counter OBJECT rt/allocation_counter.cpp)
target_include_directories(flotilla_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_allocation_counter PRIVATE flotilla_warnings)

# Network fault injection (dds/fault_injection/README.md): the per-link fault model and the fault
# table, pure and kept free of Fast DDS, and the Fast DDS transport that applies them.
add_library(flotilla_link_faults dds/fault_injection/link_faults.cpp dds/fault_injection/fault_table.cpp)
target_include_directories(flotilla_link_faults PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_link_faults PRIVATE flotilla_warnings)
flotilla_forbid_links(flotilla_link_faults fastrtps fastcdr yaml-cpp spdlog::spdlog spdlog)
add_library(flotilla_fault_transport dds/fault_injection/fault_transport.cpp)
target_include_directories(flotilla_fault_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_fault_transport PUBLIC flotilla_link_faults fastrtps Threads::Threads
                      PRIVATE flotilla_warnings)

# The DDS layer shared by the processes: loopback-only participants, topics, QoS, reader waits.
add_library(flotilla_dds dds/participant.cpp dds/topics.cpp dds/reader_waitset.cpp)
target_include_directories(flotilla_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_dds PUBLIC flotilla_msgs flotilla_fault_transport fastrtps fastcdr
                      PRIVATE flotilla_warnings)

# Real-time set-up and process statistics (no DDS, no logging: warnings are returned as text).
add_library(flotilla_realtime rt/realtime_setup.cpp)
target_include_directories(flotilla_realtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_realtime PUBLIC Threads::Threads PRIVATE flotilla_warnings)
