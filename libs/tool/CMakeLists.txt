find_package(Boost 1.71 REQUIRED COMPONENTS program_options)
find_package(Git QUIET)
set(BDEM_GIT_HASH "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=10 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE BDEM_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT BDEM_GIT_HASH)
    set(BDEM_GIT_HASH "unknown")
  endif()
endif()
configure_file(src/Version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/bdem/tool/Version.h @ONLY)

add_library(bdem_tool src/Tool.cpp)
add_library(bdem::tool ALIAS bdem_tool)
target_include_directories(bdem_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bdem_tool PUBLIC bdem::config bdem::caseio bdem::base PRIVATE Boost::program_options)
bdem_set_warnings(bdem_tool)

# bdem_add_tool(name SOURCES ... LIBS ...): one executable of the toolchain.
function(bdem_add_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE bdem::tool ${ARG_LIBS})
  bdem_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()
