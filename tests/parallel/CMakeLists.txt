# The engine's steps shared by MPI processes against the serial run (ParallelEngineTest.cpp). Run by
# mpirun, not discovered: listing the tests would start MPI without it.
add_executable(parallelEngine ParallelEngineTest.cpp)
target_link_libraries(parallelEngine PRIVATE bdem::core bdem::parallel Eigen3::Eigen GTest::gtest)
target_include_directories(parallelEngine PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
bdem_set_warnings(parallelEngine)
add_dependencies(bdem_gtests parallelEngine)
foreach(processes 2 3)
  add_test(NAME ParallelSteps.On${processes}Processes
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${processes} $<TARGET_FILE:parallelEngine>)
  # CI runs as root, which Open MPI refuses unless told; 3 processes on 2 cores need oversubscription;
  # Open MPI's own allocations at exit are not leaks of ours (the sanitizer pass)
  set_tests_properties(ParallelSteps.On${processes}Processes PROPERTIES LABELS physics TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;ASAN_OPTIONS=detect_leaks=0")
endforeach()
