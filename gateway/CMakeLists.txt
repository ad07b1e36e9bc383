# The shore side (issue 3): mission commands, telemetry, recording.
#   flotilla_gateway_recording  pure: truth assembly, mission record, telemetry log, start-up tracking, journal,
#                               the status line and status channel formats
#   flotilla_gateway_nmea       pure: NMEA 0183 sentences and AIS messages from the truth (GeographicLib)
#   flotilla_gateway_comms      Fast DDS: the gateway's participant, writer, readers, conversions, MCAP recording
#   flotilla-gateway            the process (gateway/app)

add_library(flotilla_gateway_recording STATIC
  recording/truth_assembler.cpp
  recording/truth_gap_filler.cpp
  recording/mission_recorder.cpp
  recording/telemetry_log.cpp
  recording/startup_tracker.cpp
  recording/mission_journal.cpp
  recording/status_report.cpp)
target_include_directories(flotilla_gateway_recording PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_gateway_recording
  PUBLIC flotilla_results flotilla_config flotilla_control flotilla_model
  PRIVATE flotilla_atomic_file flotilla_warnings)
# The recording logic is tested without DDS: keep transport and logging out of it.
flotilla_forbid_links(flotilla_gateway_recording fastrtps fastcdr flotilla_msgs flotilla_dds spdlog::spdlog spdlog)

find_package(PkgConfig REQUIRED)
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)  # libgeographiclib-dev
add_library(flotilla_gateway_nmea STATIC
  nmea/nmea_sentences.cpp
  nmea/ais_messages.cpp
  nmea/shore_feed.cpp)
target_include_directories(flotilla_gateway_nmea PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_gateway_nmea PUBLIC flotilla_gateway_recording PRIVATE PkgConfig::GEOGRAPHICLIB flotilla_warnings)
flotilla_forbid_links(flotilla_gateway_nmea fastrtps fastcdr flotilla_msgs flotilla_dds spdlog::spdlog spdlog)

# The web view: the state's JSON (nlohmann-json3-dev), the HTTP and WebSocket server (Boost.Beast,
# header-only, from libboost-dev) and the page in web/, built into the binary (re-read when edited).
find_package(nlohmann_json 3 REQUIRED)
foreach(asset IN ITEMS index.html view.js view.css)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/view/web/${asset})
endforeach()
file(READ view/web/index.html VIEW_INDEX_HTML)
file(READ view/web/view.js VIEW_JS)
file(READ view/web/view.css VIEW_CSS)
configure_file(view/view_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp @ONLY)
add_library(flotilla_gateway_view STATIC
  view/view_state.cpp
  view/view_server.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp)
target_include_directories(flotilla_gateway_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_gateway_view PUBLIC flotilla_gateway_recording
                      PRIVATE nlohmann_json::nlohmann_json Threads::Threads flotilla_warnings)
flotilla_forbid_links(flotilla_gateway_view fastrtps fastcdr flotilla_msgs flotilla_dds spdlog::spdlog spdlog)

add_library(flotilla_gateway_comms STATIC
  comms/gateway_comms.cpp
  comms/formation_command.cpp
  comms/mcap_recorder.cpp)
target_include_directories(flotilla_gateway_comms PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_gateway_comms
  PUBLIC flotilla_gateway_recording flotilla_dds flotilla_msgs flotilla_config flotilla_fault_transport flotilla_mcap
  PRIVATE flotilla_idl_text flotilla_warnings)

add_executable(flotilla-gateway
  app/gateway_main.cpp
  app/mission_runner.cpp
  app/mission_runner_io.cpp
  app/mission_outputs.cpp
  app/mission_status.cpp
  app/mission_shore_outputs.cpp
  app/nmea_output.cpp
  app/status_channel.cpp)
target_link_libraries(flotilla-gateway PRIVATE
  flotilla_gateway_comms flotilla_gateway_recording flotilla_gateway_nmea flotilla_gateway_view
  flotilla_dds flotilla_config flotilla_results
  spdlog::spdlog Threads::Threads flotilla_warnings)
set_target_properties(flotilla-gateway PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
