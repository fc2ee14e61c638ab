# Unit tests of calib
drilos_add_test(NAME test_calib
  SOURCES two_segment_test.cpp experiment_test.cpp synthesis_test.cpp inversion_test.cpp
          forest_inversion_test.cpp
  LIBS drilos::calib TIMEOUT 120)
