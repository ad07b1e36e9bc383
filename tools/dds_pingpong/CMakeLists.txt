# flotilla-dds-pingpong: the bare DDS round trip (the fleet's types, QoS and transport, no
# firmware in between), the baseline `tools/flotilla timing` measures beside the fleet.
add_executable(flotilla-dds-pingpong dds_pingpong_main.cpp)
target_link_libraries(flotilla-dds-pingpong PRIVATE flotilla_dds flotilla_results flotilla_realtime flotilla_warnings)
set_target_properties(flotilla-dds-pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
