# Google Benchmark targets (not run by ctest): controller and model steps.
add_executable(controller_bench controller_bench.cpp)
target_link_libraries(controller_bench PRIVATE flotilla_control flotilla_model benchmark::benchmark flotilla_warnings)
set_target_properties(controller_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(mailbox_bench mailbox_bench.cpp)
target_link_libraries(mailbox_bench PRIVATE flotilla_control_loop benchmark::benchmark flotilla_warnings)
set_target_properties(mailbox_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
