# Sources of the drainage module of drilos::core (paths relative to this file's folder).
list(APPEND DRILOS_CORE_SOURCES)
