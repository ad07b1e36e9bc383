# Tests of the firmware's executive and validation, the real-time mailboxes (common/rt) and the
# fleet plant, included from tests/CMakeLists.txt.
include(GoogleTest)

function(flotilla_firmware_test name)
  add_executable(${name} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main flotilla_warnings)
  target_compile_definitions(${name} PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# The allocation counter replaces operator new and malloc in this binary (no-heap test).
flotilla_firmware_test(executive_test flotilla_executive flotilla_allocation_counter)
flotilla_firmware_test(sample_validation_test flotilla_sample_validation)
# Forgeries a receiver must reject (huge or repeated seq, outside the clock window, FormationCommands).
flotilla_firmware_test(forgery_validation_test flotilla_sample_validation)
# The plant's screening of ActuatorCommands (answered sensor_seq among those sent).
flotilla_firmware_test(plant_command_screen_test flotilla_plant_simulation)
# The plant's truth history for a rejoining gateway's replay (header only, no DDS).
flotilla_firmware_test(truth_history_test Threads::Threads)
target_include_directories(truth_history_test PRIVATE ${PROJECT_SOURCE_DIR})
flotilla_firmware_test(mailbox_test Threads::Threads)
target_include_directories(mailbox_test PRIVATE ${PROJECT_SOURCE_DIR})
# The bound on a process's last step, its DDS participant's deletion.
flotilla_firmware_test(shutdown_watchdog_test Threads::Threads)
target_include_directories(shutdown_watchdog_test PRIVATE ${PROJECT_SOURCE_DIR})
flotilla_firmware_test(fleet_plant_test flotilla_plant_simulation flotilla_config)
# The plant's slice of a scenario (common/config/plant_slice.hpp).
flotilla_firmware_test(plant_slice_test flotilla_config)
# Each control step's report to the transmit thread exactly once, also when its wait times out
# between the control thread's write and post (the lost lockstep command).
flotilla_firmware_test(step_report_handoff_test flotilla_control_loop Threads::Threads)
# Histograms and their JSON, and the control loop's own accounting over real lockstep ticks.
flotilla_firmware_test(timing_test flotilla_control_loop flotilla_results flotilla_allocation_counter)
# The control thread's time-stamped overruns and late wake-ups: fixed capacity, overflow counted, no heap.
flotilla_firmware_test(timing_event_log_test flotilla_control_loop flotilla_allocation_counter)
# The vessel's checkpoint on disk: round trip, refused corruptions, a writer killed mid-write.
flotilla_firmware_test(checkpoint_test flotilla_checkpoint)
flotilla_firmware_test(sensor_actuator_faults_test flotilla_plant_faults)
flotilla_firmware_test(portable_math_test flotilla_model)
# The tick record: round trips, corruption and gaps reported, a recorded executive run replayed bit for bit.
flotilla_firmware_test(tick_record_test flotilla_executive)
# The writer thread: steps and their missions from two rings into whole ticks; a lost mission a gap.
flotilla_firmware_test(durable_writer_test flotilla_durable_writer)
# The vessel's answer when the lockstep plant asks again for a tick (header only).
flotilla_firmware_test(lockstep_answer_test)
target_include_directories(lockstep_answer_test PRIVATE ${PROJECT_SOURCE_DIR})
