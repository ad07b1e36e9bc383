# The MCAP writer (common/mcap/README.md): the standard library and libzstd (libzstd-dev) only.
find_package(zstd CONFIG REQUIRED)
add_library(flotilla_mcap mcap_writer.cpp)
target_include_directories(flotilla_mcap PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_mcap PRIVATE flotilla_atomic_file zstd::libzstd_shared flotilla_warnings)
