bdem_add_tool(voidSleeper SOURCES voidSleeper.cpp LIBS bdem_apps_common bdem::ballast bdem::caseio)
