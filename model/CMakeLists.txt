# Pure: Eigen and the standard library only (checked by flotilla_forbid_links at top level).
add_library(flotilla_model
  actuators.cpp
  cybership_model.cpp
  disturbance.cpp
  portable_math.cpp
  vessel_dynamics.cpp)
target_include_directories(flotilla_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_model PUBLIC Eigen3::Eigen PRIVATE flotilla_warnings)
