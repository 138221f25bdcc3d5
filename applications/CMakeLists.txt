add_library(bdem_apps_common STATIC common/CaseDictionaries.cpp common/CheckpointFolder.cpp common/StageReports.cpp)
target_include_directories(bdem_apps_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(bdem_apps_common PUBLIC bdem::config bdem::ballast bdem::geometry bdem::caseio bdem::tool)
bdem_set_warnings(bdem_apps_common)

add_subdirectory(generateGradation)
add_subdirectory(packBed)
add_subdirectory(placeSleeper)
add_subdirectory(voidSleeper)
add_subdirectory(runCyclic)
add_subdirectory(pushLateral)
add_subdirectory(analyseBreakage)

# The ParaView view of a case (etc/paraview/bdemView), next to the tools
foreach(viewFile bdemView bdemView.py)
  configure_file(${PROJECT_SOURCE_DIR}/etc/paraview/${viewFile} ${PROJECT_BINARY_DIR}/bin/${viewFile} COPYONLY)
endforeach()
