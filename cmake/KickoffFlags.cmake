# Warnings and sanitizers as INTERFACE targets: every kickoff target links
# kickoff::warnings and kickoff::sanitize instead of touching global flags.

add_library(kickoff_warnings INTERFACE)
add_library(kickoff::warnings ALIAS kickoff_warnings)
target_compile_options(kickoff_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
if(DEFINED ENV{CI} AND NOT "$ENV{CI}" STREQUAL "" AND NOT "$ENV{CI}" STREQUAL "0")
  message(STATUS "kickoff: CI is set, warnings are errors")
  target_compile_options(kickoff_warnings INTERFACE -Werror)
endif()

add_library(kickoff_sanitize INTERFACE)
add_library(kickoff::sanitize ALIAS kickoff_sanitize)
if(KICKOFF_SANITIZE)
  string(REPLACE " " "" _kickoff_sanitize "${KICKOFF_SANITIZE}")
  message(STATUS "kickoff: sanitizers ${_kickoff_sanitize}")
  target_compile_options(kickoff_sanitize INTERFACE -fsanitize=${_kickoff_sanitize}
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(kickoff_sanitize INTERFACE -fsanitize=${_kickoff_sanitize})
endif()

# kickoff_set_defaults(TARGET): the flags every kickoff target carries.
function(kickoff_set_defaults target)
  target_link_libraries(${target} PRIVATE kickoff::warnings kickoff::sanitize)
endfunction()
