# flotilla-replay: re-runs a vessel's executive on its tick record and compares bit for bit.
add_executable(flotilla-replay replay_main.cpp replay_compare.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(flotilla-replay PRIVATE flotilla_executive nlohmann_json::nlohmann_json flotilla_warnings)
target_include_directories(flotilla-replay PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(flotilla-replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
flotilla_forbid_links(flotilla-replay fastrtps fastcdr yaml-cpp spdlog::spdlog spdlog)
