cmake_minimum_required(VERSION 3.22)
project(flotilla VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FLOTILLA_WERROR "Treat warnings as errors (on in CI)" OFF)
option(FLOTILLA_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
# The simulation harness (harness/README.md) in flotilla-vessel. OFF: a vessel as a ship would run
# it, with nothing of the simulator linked in (real time only, no injected network faults).
option(FLOTILLA_HARNESS "Link the simulation harness into flotilla-vessel" ON)
# UndefinedBehaviorSanitizer and AddressSanitizer on everything built (tests/system/sanitizer_test.py
# builds and runs the unit tests so in build-sanitize/): the first report aborts the program.
option(FLOTILLA_SANITIZE "Build with -fsanitize=undefined,address (unit tests in CI)" OFF)

include(cmake/flotilla_build.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Threads REQUIRED)
if(FLOTILLA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

enable_testing()

# Bit-equal replays on the host and the Cortex-M7: the same floating-point operations in the same
# order on both. Eigen's SSE2 packets change the summation order of reductions, and the M7's FPU
# would contract a * b + c into one FMA; the elementary functions are model/portable_math's.
add_compile_options(-ffp-contract=off)
add_compile_definitions(EIGEN_DONT_VECTORIZE)
if(FLOTILLA_SANITIZE)
  add_compile_options(-fsanitize=undefined,address -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=undefined,address -fno-sanitize-recover=all)
endif()

add_subdirectory(idl)
add_subdirectory(model)
add_subdirectory(harness)
add_subdirectory(plant)
add_subdirectory(firmware)
add_subdirectory(common)
add_subdirectory(gateway)
add_subdirectory(tools)
add_subdirectory(tests)

# The pure libraries: the control law and the vessel model stay free of transport, config and
# logging, so the offline reproduction and the vessel process run the very same code.
flotilla_forbid_links(flotilla_model fastrtps fastcdr yaml-cpp spdlog::spdlog spdlog)
flotilla_forbid_links(flotilla_control fastrtps fastcdr yaml-cpp spdlog::spdlog spdlog)
flotilla_forbid_links(flotilla_executive fastrtps fastcdr flotilla_dds yaml-cpp spdlog::spdlog spdlog Threads::Threads flotilla_realtime)
