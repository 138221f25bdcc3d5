add_executable(checkStage ${PROJECT_SOURCE_DIR}/tests/support/checkStage.cpp)
target_link_libraries(checkStage PRIVATE bdem::caseio bdem::core)
bdem_set_warnings(checkStage)
set_target_properties(checkStage PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_test(NAME apps.toolBehaviour COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/toolBehaviour.sh ${PROJECT_BINARY_DIR}/bin)
# The tests without PROCESSORS 2 share the cores with another test: their tools wait passively (see
# tests/CMakeLists.txt); those that hold both cores keep OpenMP's default, which is 25 % faster alone.
set_tests_properties(apps.toolBehaviour PROPERTIES LABELS apps TIMEOUT 300 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)

add_executable(checkSleeper ${PROJECT_SOURCE_DIR}/tests/support/checkSleeper.cpp)
target_link_libraries(checkSleeper PRIVATE bdem::caseio bdem::ballast)
bdem_set_warnings(checkSleeper)
set_target_properties(checkSleeper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_test(NAME apps.sleeperInput COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sleeperInput.sh ${PROJECT_BINARY_DIR}/bin
                                        ${BDEM_TUTORIAL_WORK})
set_tests_properties(apps.sleeperInput PROPERTIES LABELS apps TIMEOUT 300 FIXTURES_REQUIRED tutorialBed
                                                  RESOURCE_LOCK tutorialRuns ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)

add_test(NAME apps.loadTests COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/loadTests.sh ${PROJECT_BINARY_DIR}/bin
                                     ${BDEM_TUTORIAL_WORK})
set_tests_properties(apps.loadTests PROPERTIES LABELS apps TIMEOUT 900 FIXTURES_REQUIRED tutorialBed
                                               RESOURCE_LOCK tutorialRuns PROCESSORS 2)

add_test(NAME apps.extremes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/extremes.sh ${PROJECT_BINARY_DIR}/bin
                                    ${BDEM_TUTORIAL_WORK})
set_tests_properties(apps.extremes PROPERTIES LABELS apps TIMEOUT 600 FIXTURES_REQUIRED tutorialBed
                                              RESOURCE_LOCK tutorialRuns PROCESSORS 2)

add_test(NAME apps.killBattery COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/killBattery.sh ${PROJECT_BINARY_DIR}/bin
                                       ${BDEM_TUTORIAL_WORK})
set_tests_properties(apps.killBattery PROPERTIES LABELS apps TIMEOUT 900 FIXTURES_REQUIRED tutorialBed
                                                 RESOURCE_LOCK tutorialRuns PROCESSORS 2)

add_test(NAME apps.stageResume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stageResume.sh ${PROJECT_BINARY_DIR}/bin
                                         ${BDEM_TUTORIAL_WORK})
set_tests_properties(apps.stageResume PROPERTIES LABELS apps TIMEOUT 600 FIXTURES_REQUIRED tutorialBed
                                                   RESOURCE_LOCK tutorialRuns PROCESSORS 2)

add_test(NAME apps.damageCorpus COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/damageCorpus.sh ${PROJECT_BINARY_DIR}/bin
                                        ${BDEM_TUTORIAL_WORK})
set_tests_properties(apps.damageCorpus PROPERTIES LABELS apps TIMEOUT 900 FIXTURES_REQUIRED tutorialBed
                                                  RESOURCE_LOCK tutorialRuns ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)

add_test(NAME apps.sleeperPaths COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sleeperPaths.sh ${PROJECT_BINARY_DIR}/bin
                                        ${BDEM_TUTORIAL_WORK})
set_tests_properties(apps.sleeperPaths PROPERTIES LABELS apps TIMEOUT 900 FIXTURES_REQUIRED tutorialBed
                                                  RESOURCE_LOCK tutorialRuns PROCESSORS 2)

add_test(NAME apps.periodicBay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/periodicBay.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(apps.periodicBay PROPERTIES LABELS apps TIMEOUT 900 PROCESSORS 2)

add_test(NAME apps.mirrorHalf COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mirrorHalf.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(apps.mirrorHalf PROPERTIES LABELS apps TIMEOUT 900 PROCESSORS 2)

add_test(NAME apps.mirrorQuarter COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mirrorQuarter.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(apps.mirrorQuarter PROPERTIES LABELS apps TIMEOUT 900 PROCESSORS 2)

# The simulating tests above run their tools on two threads and hold both cores (PROCESSORS 2), one at a
# time with the tutorial cases (RESOURCE_LOCK tutorialRuns: most copy the normal case that
# tutorial.normal makes). Under the sanitizers (the second pass of Alltest) the fixture is the Release
# pass's, finished and only read, and every case a test writes is a copy of its own; a sanitized tool
# gains only 1.35 times from its second thread (runCyclic at the test preset, 1 cycle at 500 Hz: 4.3 s on
# one, 3.2 s on two), so there they run on one thread each (BDEM_TEST_THREADS), two tests at a time.
if(BDEM_SANITIZE)
  set_tests_properties(apps.loadTests apps.extremes apps.killBattery apps.stageResume apps.sleeperPaths apps.periodicBay
                       apps.mirrorHalf apps.mirrorQuarter PROPERTIES PROCESSORS 1 RESOURCE_LOCK ""
                       ENVIRONMENT "BDEM_TEST_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
  set_tests_properties(apps.sleeperInput apps.damageCorpus PROPERTIES RESOURCE_LOCK "")
endif()

# tutorials/Allrun's way of running the support cases side by side, on stand-in cases (about 4 s)
add_test(NAME apps.sideBySide COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sideBySide.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(apps.sideBySide PROPERTIES LABELS apps TIMEOUT 120)

# the tools under MPI against the serial tutorial stages (a build with MPI only)
if(MPI_CXX_FOUND)
  add_test(NAME apps.parallelTools COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/parallelTools.sh ${PROJECT_BINARY_DIR}/bin
                                           ${BDEM_TUTORIAL_WORK})
  set_tests_properties(apps.parallelTools PROPERTIES LABELS apps TIMEOUT 1200 FIXTURES_REQUIRED tutorialBed
                                                     RESOURCE_LOCK tutorialRuns PROCESSORS 2 SKIP_RETURN_CODE 77)
endif()
