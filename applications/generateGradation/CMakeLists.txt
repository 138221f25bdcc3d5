bdem_add_tool(generateGradation SOURCES generateGradation.cpp LIBS bdem_apps_common bdem::ballast bdem::caseio)
