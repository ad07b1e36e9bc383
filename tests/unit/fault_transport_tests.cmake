# Tests of the network fault injection (harness/) and of the participant's transports: the per-link fault model, the
# fault table, the transport's queue on a real socket and two real participants end to end.
# Included from tests/CMakeLists.txt. End-to-end cases use DDS domains 150..159 and 168, 169, 174.
include(GoogleTest)

add_executable(fault_transport_test ${CMAKE_CURRENT_LIST_DIR}/fault_transport_test.cpp)
# The allocation counter replaces operator new and malloc in this binary (no-heap checks).
target_link_libraries(fault_transport_test PRIVATE flotilla_fault_transport flotilla_allocation_counter GTest::gtest_main
                      flotilla_warnings)
gtest_discover_tests(fault_transport_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# The lockstep tick gate of one vessel (harness/lockstep_gate.hpp).
add_executable(lockstep_gate_test ${CMAKE_CURRENT_LIST_DIR}/lockstep_gate_test.cpp)
target_link_libraries(lockstep_gate_test PRIVATE flotilla_vessel_harness GTest::gtest_main flotilla_warnings)
gtest_discover_tests(lockstep_gate_test DISCOVERY_TIMEOUT 60)

# Shared memory sized by role (common/dds/participant.hpp): a real participant, DDS domain 168.
add_executable(shm_capacity_test ${CMAKE_CURRENT_LIST_DIR}/shm_capacity_test.cpp)
target_link_libraries(shm_capacity_test PRIVATE flotilla_dds GTest::gtest_main flotilla_warnings)
gtest_discover_tests(shm_capacity_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# Lockstep truth flow control (common/dds/topics.hpp, plant/comms/truth_publisher.hpp): two real
# participants on DDS domain 169.
add_executable(truth_flow_control_test ${CMAKE_CURRENT_LIST_DIR}/truth_flow_control_test.cpp)
target_link_libraries(truth_flow_control_test PRIVATE flotilla_plant_comms spdlog::spdlog GTest::gtest_main flotilla_warnings)
gtest_discover_tests(truth_flow_control_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 90)

# A vessel's NavState subscriber hears the other vessels and not itself (common/dds/topics.hpp):
# two real participants on DDS domain 174.
add_executable(nav_partition_test ${CMAKE_CURRENT_LIST_DIR}/nav_partition_test.cpp)
target_link_libraries(nav_partition_test PRIVATE flotilla_dds GTest::gtest_main flotilla_warnings)
gtest_discover_tests(nav_partition_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
