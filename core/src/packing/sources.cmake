# Sources of the packing module of drilos::core (paths relative to this file's folder).
list(APPEND DRILOS_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/relax.cpp
  ${CMAKE_CURRENT_LIST_DIR}/generate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/packing_settings.cpp
  ${CMAKE_CURRENT_LIST_DIR}/packing_io.cpp
  ${CMAKE_CURRENT_LIST_DIR}/summary.cpp
  ${CMAKE_CURRENT_LIST_DIR}/spatial_order.cpp)
# Preset lookup falls back on the source tree's data/ folder
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/packing_settings.cpp PROPERTIES
  COMPILE_DEFINITIONS "DRILOS_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
