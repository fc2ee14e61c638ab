# One small main per stage; no physics or statistics here.
# drilos_add_executable(NAME drilos-pack SOURCES pack_main.cpp LIBS drilos::core)
function(drilos_add_executable)
  cmake_parse_arguments(E "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${E_NAME} ${E_SOURCES})
  target_link_libraries(${E_NAME} PRIVATE ${E_LIBS} CLI11::CLI11 drilos_warnings)
  target_compile_definitions(${E_NAME} PRIVATE DRILOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# Experiment processing and calibration (calib/)
drilos_add_executable(NAME drilos-experiment SOURCES experiment_main.cpp LIBS drilos::calib)
drilos_add_executable(NAME drilos-calibrate SOURCES calibrate_main.cpp LIBS drilos::calib)
drilos_add_executable(NAME drilos-train SOURCES train_main.cpp LIBS drilos::ml)
