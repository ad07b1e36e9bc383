add_subdirectory(config)
add_subdirectory(results)
add_subdirectory(mcap)

# Per-thread allocation counting (replaces operator new and malloc in the program that links it).
# An OBJECT library so the replacements are always linked in.
add_library(flotilla_allocation_counter OBJECT rt/allocation_counter.cpp)
target_include_directories(flotilla_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_allocation_counter PRIVATE flotilla_warnings)

# The DDS layer shared by the processes: loopback-only participants, topics, QoS, reader waits.
find_package(OpenSSL REQUIRED)  # libssl-dev, a dependency of libfastrtps-dev: security_diagnosis
add_library(flotilla_dds dds/participant.cpp dds/topics.cpp dds/reader_waitset.cpp dds/security_diagnosis.cpp
            dds/idl_capacity_checks.cpp)  # the IDL's array sizes against common/fleet_capacity.hpp
target_include_directories(flotilla_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_dds PUBLIC flotilla_msgs fastrtps fastcdr
                      PRIVATE flotilla_warnings OpenSSL::Crypto)

# Real-time set-up and process statistics (no DDS, no logging: warnings are returned as text).
add_library(flotilla_realtime rt/realtime_setup.cpp)
target_include_directories(flotilla_realtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_realtime PUBLIC Threads::Threads PRIVATE flotilla_warnings)
