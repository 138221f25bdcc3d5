bdem_add_tool(packBed SOURCES packBed.cpp LIBS bdem_apps_common bdem::ballast bdem::caseio)
