# Sources of the drainage module of drilos::core (paths relative to this file's folder).
list(APPEND DRILOS_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/invasion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/transfer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/force_field.cpp
  ${CMAKE_CURRENT_LIST_DIR}/textural.cpp)
