# Google Benchmark targets (not run by ctest): controller and model steps.
add_executable(controller_bench controller_bench.cpp)
target_link_libraries(controller_bench PRIVATE flotilla_control flotilla_model benchmark::benchmark flotilla_warnings)
set_target_properties(controller_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(mailbox_bench mailbox_bench.cpp)
target_link_libraries(mailbox_bench PRIVATE flotilla_control_loop benchmark::benchmark flotilla_warnings)
set_target_properties(mailbox_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The continuous reproduction's integrators side by side, on the paper's 120 s run.
add_executable(continuous_integrator_bench continuous_integrator_bench.cpp)
target_link_libraries(continuous_integrator_bench PRIVATE flotilla_reproduction flotilla_config benchmark::benchmark flotilla_warnings)
target_compile_definitions(continuous_integrator_bench PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(continuous_integrator_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The shore side's web-view state and NMEA/AIS sentences beside its own record step (the baseline).
add_executable(shore_outputs_bench shore_outputs_bench.cpp)
target_link_libraries(shore_outputs_bench PRIVATE flotilla_gateway_view flotilla_gateway_nmea flotilla_config
                      benchmark::benchmark flotilla_warnings)
target_compile_definitions(shore_outputs_bench PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(shore_outputs_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
