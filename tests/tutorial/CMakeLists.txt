foreach(case normal)
  add_test(NAME tutorial.${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/runTutorial.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin ${case})
  set_tests_properties(tutorial.${case} PROPERTIES LABELS tutorial TIMEOUT 900)
endforeach()
