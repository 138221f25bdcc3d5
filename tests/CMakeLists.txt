include(GoogleTest)
# every GoogleTest executable, so the sanitizer pass of Alltest can build just these
add_custom_target(bdem_gtests)
# bdem_add_gtest(name LABEL label SOURCES ...): one gtest executable, its tests registered with ctest.
function(bdem_add_gtest name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} Eigen3::Eigen GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  bdem_set_warnings(${name})
  bdem_precompile(${name} GTEST)
  # These run two at a time (ctest -j2), some on 2 or 4 threads: OpenMP threads that spin while they
  # wait take the cores from the other test, and the pair then runs 10 to 40 times slower (measured:
  # the unit and physics tests in 224 s instead of 28 s). Passive waiting gives the cores back.
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
                       DISCOVERY_TIMEOUT 60)
  add_dependencies(bdem_gtests ${name})
endfunction()
# Where tutorial.normal runs the tutorials (the tutorialBed fixture that the apps tests copy). The
# sanitizer build of Alltest points it at the Release build's folder and runs the apps tests on that
# fixture without making its own (ctest -FS tutorialBed): the stage files are the same format.
set(BDEM_TUTORIAL_WORK ${PROJECT_BINARY_DIR}/tutorialRuns CACHE PATH "work folder of the tutorial tests")
add_subdirectory(unit)
add_subdirectory(physics)
if(MPI_CXX_FOUND)
  add_subdirectory(parallel)
endif()
add_subdirectory(apps)
add_subdirectory(regression)
add_subdirectory(tutorial)
