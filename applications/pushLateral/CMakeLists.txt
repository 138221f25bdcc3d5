bdem_add_tool(pushLateral SOURCES pushLateral.cpp LIBS bdem_apps_common bdem::ballast bdem::caseio)
