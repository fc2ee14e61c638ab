# Sources of the dem module of drilos::core (paths relative to this file's folder).
# One file per stage of a step (update_neighbours → contact_forces → integrate → apply_walls);
# step_loop.cpp schedules the contact and particle passes (fused steps()).
list(APPEND DRILOS_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cell_grid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/update_neighbours.cpp
  ${CMAKE_CURRENT_LIST_DIR}/contact_forces.cpp
  ${CMAKE_CURRENT_LIST_DIR}/step_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/integrate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/apply_walls.cpp
  ${CMAKE_CURRENT_LIST_DIR}/step.cpp
  ${CMAKE_CURRENT_LIST_DIR}/diagnostics.cpp
  ${CMAKE_CURRENT_LIST_DIR}/state_io.cpp)
