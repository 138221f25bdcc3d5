find_package(Boost 1.71 REQUIRED COMPONENTS program_options)
find_package(Git QUIET)
# the commit is taken at build time, not at configure time (cmake/GitVersion.cmake)
set(bdem_version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/bdem/tool/Version.h)
add_custom_target(bdem_version
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/src/Version.h.in -DOUT=${bdem_version_header}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION} "-DGIT_EXECUTABLE=${GIT_EXECUTABLE}"
          -P ${PROJECT_SOURCE_DIR}/cmake/GitVersion.cmake
  BYPRODUCTS ${bdem_version_header}
  COMMENT "Version header from the current commit"
  VERBATIM)

add_library(bdem_tool src/Tool.cpp)
add_library(bdem::tool ALIAS bdem_tool)
target_include_directories(bdem_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bdem_tool PUBLIC bdem::config bdem::caseio bdem::base PRIVATE Boost::program_options)
if(MPI_CXX_FOUND)
  target_link_libraries(bdem_tool PRIVATE bdem::parallel)
  target_compile_definitions(bdem_tool PRIVATE BDEM_HAVE_MPI)
endif()
bdem_set_warnings(bdem_tool)
add_dependencies(bdem_tool bdem_version)

# bdem_add_tool(name SOURCES ... LIBS ...): one executable of the toolchain.
function(bdem_add_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE bdem::tool ${ARG_LIBS})
  bdem_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()
