add_test(NAME regression.dictionaries
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dictionaries.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin)
add_test(NAME regression.threadDeterminism COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/threadDeterminism.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(regression.dictionaries PROPERTIES LABELS regression TIMEOUT 60 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
set_tests_properties(regression.threadDeterminism PROPERTIES LABELS regression TIMEOUT 900 PROCESSORS 2)
add_test(NAME regression.peerBenchmark
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peerBenchmark.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(regression.peerBenchmark PROPERTIES LABELS regression TIMEOUT 300 PROCESSORS 2
                     ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
