# Host tools for the Cortex-M7 port: a synthetic tick record and a bitwise comparison of outputs.
# Its own small project (nothing is added to the main build), built in build-port:
#   cmake -S port/cortex-m7/host_tools -B build-port && cmake --build build-port
# It compiles the same pure sources as the host's flotilla_model, flotilla_control and
# flotilla_executive, with the floating-point settings of the bit-equality rule
# (-ffp-contract=off, no Eigen vectorization).
cmake_minimum_required(VERSION 3.20)
project(flotilla_port_host_tools LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)  # compare_outputs --json

get_filename_component(FLOTILLA_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)
file(GLOB FLOTILLA_MODEL_SOURCES CONFIGURE_DEPENDS "${FLOTILLA_ROOT}/model/*.cpp")
file(GLOB FLOTILLA_CONTROL_SOURCES CONFIGURE_DEPENDS "${FLOTILLA_ROOT}/firmware/control/*.cpp")

add_library(flotilla_core_host STATIC
  ${FLOTILLA_MODEL_SOURCES} ${FLOTILLA_CONTROL_SOURCES}
  "${FLOTILLA_ROOT}/firmware/executive/vessel_executive.cpp"
  "${FLOTILLA_ROOT}/firmware/executive/tick_record.cpp")
target_include_directories(flotilla_core_host PUBLIC "${FLOTILLA_ROOT}")
target_link_libraries(flotilla_core_host PUBLIC Eigen3::Eigen)
target_compile_options(flotilla_core_host PUBLIC -ffp-contract=off)
target_compile_definitions(flotilla_core_host PUBLIC EIGEN_DONT_VECTORIZE)

foreach(tool make_record compare_outputs host_replay)
  add_executable(${tool} ${tool}.cpp file_stream.cpp)
  target_link_libraries(${tool} PRIVATE flotilla_core_host nlohmann_json::nlohmann_json)
  target_compile_options(${tool} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion)
endforeach()
