bdem_add_tool(runCyclic SOURCES runCyclic.cpp CyclicReports.cpp LIBS bdem_apps_common bdem::ballast bdem::caseio)
