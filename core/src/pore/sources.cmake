# Sources of the pore module of drilos::core (paths relative to this file's folder).
list(APPEND DRILOS_CORE_SOURCES)
