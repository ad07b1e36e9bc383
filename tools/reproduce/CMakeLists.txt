# The offline reproduction: all vessels of a scenario in one process, continuous-time (the paper)
# or sampled-data (the firmware's executive and law, the very same code the vessels run).
add_library(flotilla_reproduction continuous_fleet.cpp continuous_run.cpp exponential_rk4.cpp switching_integrator.cpp
  sampled_fleet.cpp fleet_lyapunov.cpp)
target_include_directories(flotilla_reproduction PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_reproduction
  PUBLIC flotilla_executive flotilla_control flotilla_model flotilla_config flotilla_results
  PRIVATE Boost::headers flotilla_warnings)

add_executable(flotilla-reproduce reproduce_main.cpp)
target_link_libraries(flotilla-reproduce PRIVATE flotilla_reproduction flotilla_warnings)
set_target_properties(flotilla-reproduce PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
