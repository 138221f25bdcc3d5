# Run at every build (cmake -P): writes OUT from the template IN with the commit the sources are at, so
# that a tool's log names the commit it was built from, not the one the build folder was configured at.
# OUT is rewritten only when its text changes, so an unchanged commit rebuilds nothing.
# Variables: IN, OUT, SOURCE_DIR, PROJECT_VERSION, GIT_EXECUTABLE (may be empty).
set(BDEM_GIT_HASH "unknown")
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=10 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE hash OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
  if(NOT failed AND hash)
    set(BDEM_GIT_HASH "${hash}")
    # tracked files that differ from the commit: the build is not that commit's
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
                    OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(changes)
      string(APPEND BDEM_GIT_HASH "-modified")
    endif()
  endif()
endif()
set(PROJECT_SOURCE_DIR "${SOURCE_DIR}")
configure_file(${IN} ${OUT}.new @ONLY)
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.new ${OUT})
file(REMOVE ${OUT}.new)
