# The case-directory tools (generateGradation, packBed, ...) are added here as they arrive.
