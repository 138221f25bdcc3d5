add_subdirectory(base)
add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(caseio)
