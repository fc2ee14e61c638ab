# Unit tests of core/dem (one file per source; scenes from tests/support/dem_scenes.hpp)
drilos_add_test(NAME test_dem
  SOURCES contact_law_test.cpp integrate_test.cpp model_test.cpp apply_walls_test.cpp
          state_io_test.cpp step_test.cpp diagnostics_test.cpp contact_kernel_test.cpp
          step_loop_test.cpp
  LIBS drilos::core TIMEOUT 120)
target_include_directories(test_dem PRIVATE ${PROJECT_SOURCE_DIR}/core/src)  # contact_kernel.hpp
