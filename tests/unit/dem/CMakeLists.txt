# Unit tests of core/dem
drilos_add_test(NAME test_dem
  SOURCES contact_law_test.cpp integrate_test.cpp
  LIBS drilos::core TIMEOUT 120)
