include(GoogleTest)

# Unit tests of the pure libraries.

function(flotilla_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE flotilla_control flotilla_model GTest::gtest_main flotilla_warnings)
  target_compile_definitions(${name} PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

flotilla_unit_test(vessel_model_test unit/vessel_model_test.cpp)
flotilla_unit_test(reference_test unit/reference_test.cpp)
flotilla_unit_test(formation_controller_test unit/formation_controller_test.cpp)
flotilla_unit_test(no_heap_test unit/no_heap_test.cpp)
target_link_libraries(no_heap_test PRIVATE flotilla_allocation_counter)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/config_tests.cmake)
  include(unit/config_tests.cmake)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/system/system_tests.cmake)
  include(system/system_tests.cmake)
endif()
if(FLOTILLA_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
