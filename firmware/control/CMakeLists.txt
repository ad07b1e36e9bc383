# Pure: Eigen, the standard library and the pure vessel model only (checked at top level).
add_library(flotilla_control
  reference.cpp
  formation_potential.cpp
  formation_controller.cpp)
target_include_directories(flotilla_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_control PUBLIC flotilla_model Eigen3::Eigen PRIVATE flotilla_warnings)
