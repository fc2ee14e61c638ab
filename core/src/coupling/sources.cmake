# Sources of the coupling module of drilos::core (paths relative to this file's folder).
list(APPEND DRILOS_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/bridge.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bridge_forces.cpp
  ${CMAKE_CURRENT_LIST_DIR}/drainage_run.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observe.cpp
  ${CMAKE_CURRENT_LIST_DIR}/packing_input.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simulation_settings.cpp)
