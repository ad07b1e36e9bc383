# The vessel's control core on a bare-metal Cortex-M7 (QEMU mps2-an500): the host's pure sources
# (model/, firmware/control/, the executive and its tick record), referenced by path, plus the
# port's start-up, semihosting and replay. A project of its own, configured with the toolchain:
#   cmake -S port/cortex-m7 -B build-cortex-m7 -DCMAKE_TOOLCHAIN_FILE=../../cmake/toolchain-cortex-m7.cmake
cmake_minimum_required(VERSION 3.20)
project(flotilla_cortex_m7 LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR NOT CMAKE_CXX_COMPILER MATCHES "arm-none-eabi")
  message(FATAL_ERROR "configure with -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-cortex-m7.cmake")
endif()

# The toolchain's flags arrive through CMAKE_<LANG>_FLAGS_INIT; a CMAKE_CXX_FLAGS given on the
# command line replaces them, so refuse a build that lost the target or the floating-point rules.
foreach(flag -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb)
  if(NOT " ${CMAKE_CXX_FLAGS} " MATCHES " ${flag} ")
    message(FATAL_ERROR "CMAKE_CXX_FLAGS lacks ${flag}: keep the toolchain file's flags")
  endif()
endforeach()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the project's Python (Debian's)")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

get_filename_component(FLOTILLA_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(FLOTILLA_EIGEN_INCLUDE_DIR "/usr/include/eigen3" CACHE PATH "Eigen's headers (header-only)")
set(FLOTILLA_PORT_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# The same files as flotilla_model, flotilla_control and flotilla_executive build on the host.
file(GLOB FLOTILLA_MODEL_SOURCES CONFIGURE_DEPENDS "${FLOTILLA_ROOT}/model/*.cpp")
file(GLOB FLOTILLA_CONTROL_SOURCES CONFIGURE_DEPENDS "${FLOTILLA_ROOT}/firmware/control/*.cpp")
set(FLOTILLA_EXECUTIVE_SOURCES
  "${FLOTILLA_ROOT}/firmware/executive/vessel_executive.cpp"
  "${FLOTILLA_ROOT}/firmware/executive/tick_record.cpp")

# Per-function stack usage (.su) and the call graph with it (.ci) for port_report.py.
set(FLOTILLA_STACK_FLAGS -fstack-usage -fcallgraph-info=su)
set(FLOTILLA_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wold-style-cast -Wnon-virtual-dtor)

add_library(flotilla_core_m7 STATIC
  ${FLOTILLA_MODEL_SOURCES} ${FLOTILLA_CONTROL_SOURCES} ${FLOTILLA_EXECUTIVE_SOURCES})
target_include_directories(flotilla_core_m7 PUBLIC "${FLOTILLA_ROOT}")
target_include_directories(flotilla_core_m7 SYSTEM PUBLIC "${FLOTILLA_EIGEN_INCLUDE_DIR}")
target_compile_options(flotilla_core_m7 PRIVATE ${FLOTILLA_STACK_FLAGS} ${FLOTILLA_WARNINGS})

# The start-up, semihosting and the linker script: shared by the replay and the heap probe.
add_library(flotilla_m7_runtime STATIC startup.cpp semihosting.cpp)
target_include_directories(flotilla_m7_runtime PUBLIC "${FLOTILLA_ROOT}")
target_link_libraries(flotilla_m7_runtime PUBLIC flotilla_core_m7)
target_compile_options(flotilla_m7_runtime PRIVATE ${FLOTILLA_STACK_FLAGS} ${FLOTILLA_WARNINGS})
target_link_options(flotilla_m7_runtime INTERFACE
  "-T${FLOTILLA_PORT_DIR}/mps2_an500.ld" "-Wl,-Map=$<TARGET_PROPERTY:NAME>.map" -Wl,--print-memory-usage)

# An ELF with the no-heap rule: linked, then checked (check_no_heap.py deletes an ELF that
# defines or references any allocator, so no build ever leaves one behind).
function(flotilla_m7_executable name)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${FLOTILLA_PORT_DIR}/mps2_an500.ld")
  target_link_libraries(${name} PRIVATE flotilla_m7_runtime)
  target_compile_options(${name} PRIVATE ${FLOTILLA_STACK_FLAGS} ${FLOTILLA_WARNINGS})
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND "${Python3_EXECUTABLE}" "${FLOTILLA_PORT_DIR}/check_no_heap.py" --nm "${CMAKE_NM}" --delete-on-failure
            "$<TARGET_FILE:${name}>"
    VERBATIM)
endfunction()

flotilla_m7_executable(replay replay_main.cpp replay_stats.cpp instruction_counter.cpp)

# The check must fail on purpose: a probe that calls malloc (with its own _sbrk so that it links)
# is never built by default; the test builds it and expects the no-heap check to reject it.
flotilla_m7_executable(heap_probe tests/heap_probe.cpp)
set_target_properties(heap_probe PROPERTIES EXCLUDE_FROM_ALL TRUE)

enable_testing()
add_test(NAME port_no_heap_check_rejects_malloc
  COMMAND "${Python3_EXECUTABLE}" "${FLOTILLA_PORT_DIR}/tests/expect_heap_probe_rejected.py"
          --build-dir "${CMAKE_BINARY_DIR}" --elf "$<TARGET_FILE_DIR:replay>/heap_probe.elf")
add_test(NAME port_no_heap_check_accepts_replay
  COMMAND "${Python3_EXECUTABLE}" "${FLOTILLA_PORT_DIR}/check_no_heap.py" --nm "${CMAKE_NM}" "$<TARGET_FILE:replay>")

# The whole path: a host record (host_tools, built in build-port) replayed in QEMU, bit-equal.
set(FLOTILLA_PORT_HOST_TOOLS_DIR "${FLOTILLA_ROOT}/build-port" CACHE PATH "where port/cortex-m7/host_tools is built")
find_program(FLOTILLA_QEMU_ARM qemu-system-arm)
if(FLOTILLA_QEMU_ARM)
  add_test(NAME port_replay_bit_equal
    COMMAND bash "${FLOTILLA_PORT_DIR}/tests/replay_bit_equal.sh" "${FLOTILLA_PORT_HOST_TOOLS_DIR}"
            "$<TARGET_FILE:replay>" "${CMAKE_BINARY_DIR}/replay_test")
endif()
