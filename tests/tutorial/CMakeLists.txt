# The support cases share one packed bed and placed sleeper: tutorial.normal makes them (a fixture) and
# the hanging cases branch from it, in one work folder under the build tree.
foreach(case normal endsHanging middleHanging endsAndMiddleHanging)
  add_test(NAME tutorial.${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/runTutorial.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                   ${BDEM_TUTORIAL_WORK} ${case})
  # PROCESSORS 2: the tools run on two threads, and OpenMP sharing the cores with another test runs
  # at a fraction of its speed
  set_tests_properties(tutorial.${case} PROPERTIES LABELS tutorial TIMEOUT 1200 RESOURCE_LOCK tutorialRuns
                                                   PROCESSORS 2)
  if(case STREQUAL normal)
    set_tests_properties(tutorial.${case} PROPERTIES FIXTURES_SETUP tutorialBed)
  else()
    set_tests_properties(tutorial.${case} PROPERTIES FIXTURES_REQUIRED tutorialBed)
  endif()
endforeach()
add_test(NAME tutorial.compareCases COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compareCases.sh ${BDEM_TUTORIAL_WORK} ${PROJECT_SOURCE_DIR})
set_tests_properties(tutorial.compareCases PROPERTIES LABELS tutorial TIMEOUT 120 RESOURCE_LOCK tutorialRuns
                     DEPENDS "tutorial.endsHanging;tutorial.middleHanging;tutorial.endsAndMiddleHanging"
                     FIXTURES_REQUIRED tutorialBed)
add_test(NAME tutorial.paraviewOpens COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraviewOpens.sh ${BDEM_TUTORIAL_WORK})
set_tests_properties(tutorial.paraviewOpens PROPERTIES LABELS tutorial TIMEOUT 1800 RESOURCE_LOCK tutorialRuns
                     DEPENDS tutorial.compareCases FIXTURES_REQUIRED tutorialBed SKIP_RETURN_CODE 77)
add_test(NAME tutorial.paraviewPictures
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraviewPictures.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${BDEM_TUTORIAL_WORK})
set_tests_properties(tutorial.paraviewPictures PROPERTIES LABELS tutorial TIMEOUT 1800 RESOURCE_LOCK tutorialRuns
                     DEPENDS tutorial.compareCases FIXTURES_REQUIRED tutorialBed SKIP_RETURN_CODE 77 PROCESSORS 2)
# a tutorial's Allrun killed during runCyclic and run again resumes it (about 25 s; not under the sanitizers)
add_test(NAME tutorial.allrunResume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/allrunResume.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${BDEM_TUTORIAL_WORK})
set_tests_properties(tutorial.allrunResume PROPERTIES LABELS tutorial TIMEOUT 600 RESOURCE_LOCK tutorialRuns
                     FIXTURES_REQUIRED tutorialBed DEPENDS tutorial.normal PROCESSORS 2)
