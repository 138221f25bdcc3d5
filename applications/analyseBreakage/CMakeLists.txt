bdem_add_tool(analyseBreakage SOURCES analyseBreakage.cpp LIBS bdem::ballast bdem::caseio)
