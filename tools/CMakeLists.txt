add_subdirectory(reproduce)
