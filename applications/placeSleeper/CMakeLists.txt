bdem_add_tool(placeSleeper SOURCES placeSleeper.cpp LIBS bdem_apps_common bdem::ballast bdem::caseio)
