bdem_add_gtest(unitBase LABEL unit SOURCES base/ErrorTest.cpp base/ProgressTest.cpp LIBS bdem::base)
bdem_add_gtest(unitCore LABEL unit
  SOURCES core/MaterialTest.cpp core/MassPropertiesTest.cpp core/NeighbourSearchTest.cpp
          core/ValidationTest.cpp core/ContactForcesTest.cpp core/PhaseTimingTest.cpp core/RotationTest.cpp core/DampingTest.cpp
  LIBS bdem::core)
bdem_add_gtest(unitConfig LABEL unit SOURCES config/DictionaryTest.cpp LIBS bdem::config)
bdem_add_gtest(unitTool LABEL unit SOURCES tool/ResumeDifferencesTest.cpp LIBS bdem::tool)
bdem_add_gtest(unitCaseIo LABEL unit SOURCES caseio/CaseIoTest.cpp caseio/StateTablesTest.cpp LIBS bdem::caseio)
bdem_add_gtest(unitGeometry LABEL unit SOURCES geometry/BedSectionTest.cpp geometry/SolidTest.cpp LIBS bdem::geometry)
bdem_add_gtest(unitBallast LABEL unit SOURCES ballast/GradationTest.cpp ballast/SleeperTest.cpp ballast/LoadTestsTest.cpp
               ballast/PackingStepsTest.cpp LIBS bdem::ballast)
# the phases that build a bed are the library's own steps, not its interface
target_include_directories(unitBallast PRIVATE ${PROJECT_SOURCE_DIR}/libs/ballast/src)
