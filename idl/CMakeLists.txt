include(${PROJECT_SOURCE_DIR}/cmake/fastddsgen.cmake)
flotilla_add_idl_library(flotilla_msgs IDL flotilla.idl)
