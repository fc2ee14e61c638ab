# Sources of the coupling module of drilos::core (paths relative to this file's folder).
list(APPEND DRILOS_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/bridge.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bridge_forces.cpp
  ${CMAKE_CURRENT_LIST_DIR}/drainage_run.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_open.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_invade.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_forces.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_equilibrate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_retriangulate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_observe.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_checkpoint.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observe.cpp
  ${CMAKE_CURRENT_LIST_DIR}/packing_input.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simulation_settings.cpp)

# --- observables (branch obs): per-pressure-step observables and ParaView output ---
list(APPEND DRILOS_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/observables_surface.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observables_flow.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observables_amg.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observables_section.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observables_stats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observables_vtk.cpp)
# --- end observables ---
