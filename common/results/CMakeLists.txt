# Run records and metrics shared by the offline reproduction and the gateway: trajectory.csv,
# lyapunov.csv, metrics.json with the scenario's checks. Standard library, Eigen and nlohmann (JSON).
find_package(nlohmann_json 3 REQUIRED)  # nlohmann-json3-dev: every JSON file the project writes
add_library(flotilla_results run_recorder.cpp timing_json.cpp)
target_include_directories(flotilla_results PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_results PUBLIC flotilla_control flotilla_model nlohmann_json::nlohmann_json
                      PRIVATE flotilla_warnings)

# Fixed-size checkpoint files: atomic write (temporary file, rename), exact read, CRC-32. POSIX only.
add_library(flotilla_atomic_file atomic_file.cpp)
target_include_directories(flotilla_atomic_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_atomic_file PRIVATE flotilla_warnings)
