# flotilla_add_idl_library(<target> IDL <file.idl>)
# Runs fastddsgen (Debian's 2.3.0) at build time into ${CMAKE_CURRENT_BINARY_DIR}/<target>_gen and
# builds the generated code into a static library. Generated for <base>.idl:
#   <base>.h <base>.cxx <base>PubSubTypes.h <base>PubSubTypes.cxx
# -replace is required (without it fastddsgen skips existing files and exits 0); the output
# folder must exist beforehand. Generated code is compiled without the project's warnings and its
# headers are SYSTEM includes, so -Werror never trips on it.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

function(flotilla_add_idl_library target)
  cmake_parse_arguments(ARG "" "IDL" "" ${ARGN})
  set(outdir "${CMAKE_CURRENT_BINARY_DIR}/${target}_gen")
  get_filename_component(idl_abs "${ARG_IDL}" ABSOLUTE)
  get_filename_component(idl_dir "${idl_abs}" DIRECTORY)
  get_filename_component(base "${idl_abs}" NAME_WE)
  set(headers "${outdir}/${base}.h" "${outdir}/${base}PubSubTypes.h")
  set(sources "${outdir}/${base}.cxx" "${outdir}/${base}PubSubTypes.cxx")
  add_custom_command(
    OUTPUT ${headers} ${sources}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${outdir}"
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -d "${outdir}" -I "${idl_dir}" "${idl_abs}"
    DEPENDS "${idl_abs}"
    COMMENT "fastddsgen ${base}.idl"
    VERBATIM)
  add_library(${target} STATIC ${sources} ${headers})
  target_include_directories(${target} SYSTEM PUBLIC "${outdir}")
  target_link_libraries(${target} PUBLIC fastrtps fastcdr)
  set_source_files_properties(${sources} PROPERTIES COMPILE_OPTIONS "-w")
endfunction()
