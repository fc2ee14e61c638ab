# drilos::calib — strain-pressure curve analysis, experiment processing, NLopt inversion.
# Knows drilos::ml and NLopt (NLopt inside the inversion source only).
add_library(drilos_calib STATIC
  src/empirical.cpp
  src/calibration_io.cpp
  src/experiment.cpp
  src/forest_surrogate.cpp
  src/inversion.cpp
  src/synthesis.cpp
  src/two_segment.cpp)
add_library(drilos::calib ALIAS drilos_calib)
target_include_directories(drilos_calib PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(drilos_calib PUBLIC drilos::ml drilos::base
                                   PRIVATE NLopt::nlopt drilos_warnings)
