add_executable(benchWorkload benchWorkload.cpp)
target_link_libraries(benchWorkload PRIVATE bdem::core)
bdem_set_warnings(benchWorkload)
if(MPI_CXX_FOUND)
  target_link_libraries(benchWorkload PRIVATE bdem::parallel)
  target_compile_definitions(benchWorkload PRIVATE BDEM_HAVE_MPI)
endif()
get_filename_component(BDEM_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(benchWorkload PRIVATE
  BDEM_DEFAULT_BENCH_INPUT="${BDEM_SHARED_DIR}/bench/peers/data/settled_20k.txt")

add_executable(benchStepLimit benchStepLimit.cpp)
target_link_libraries(benchStepLimit PRIVATE bdem::core bdem::caseio)
bdem_set_warnings(benchStepLimit)

add_executable(restReport restReport.cpp)
target_link_libraries(restReport PRIVATE bdem::core bdem::caseio)
bdem_set_warnings(restReport)
