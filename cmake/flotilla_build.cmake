# Shared build settings: one INTERFACE target for warnings, and a configure-time guard that keeps
# the pure libraries pure.

add_library(flotilla_warnings INTERFACE)
target_compile_options(flotilla_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wold-style-cast -Wnon-virtual-dtor)
if(FLOTILLA_WERROR)
  target_compile_options(flotilla_warnings INTERFACE -Werror)
endif()

# Refuse, at configure time, a link from TARGET to any of the named libraries, directly or
# through the INTERFACE_LINK_LIBRARIES of what it links.
function(flotilla_forbid_links target)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue current)
    if(current IN_LIST seen OR NOT TARGET ${current})
      continue()
    endif()
    list(APPEND seen ${current})
    get_target_property(libs ${current} LINK_LIBRARIES)
    get_target_property(ilibs ${current} INTERFACE_LINK_LIBRARIES)
    foreach(lib IN LISTS libs ilibs)
      if(lib MATCHES "NOTFOUND")
        continue()
      endif()
      foreach(bad IN LISTS ARGN)
        if(lib STREQUAL bad)
          message(FATAL_ERROR "${target} must stay free of ${bad} (linked through ${current})")
        endif()
      endforeach()
      list(APPEND queue ${lib})
    endforeach()
  endwhile()
endfunction()
