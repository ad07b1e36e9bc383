include(${PROJECT_SOURCE_DIR}/cmake/fastddsgen.cmake)
flotilla_add_idl_library(flotilla_msgs IDL flotilla.idl)

# The IDL's text in a library (flotilla::msg::kIdlText, idl/idl_text.hpp), for recordings that carry
# their schema: the gateway's MCAP file (gateway/comms/mcap_recorder.cpp). Re-read when it changes.
file(READ flotilla.idl FLOTILLA_IDL_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS flotilla.idl)
configure_file(idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp @ONLY)
add_library(flotilla_idl_text STATIC ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp)
target_include_directories(flotilla_idl_text PUBLIC ${PROJECT_SOURCE_DIR})
