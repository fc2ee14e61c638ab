# Unit tests of core/drainage
drilos_add_test(NAME test_drainage
  SOURCES invasion_test.cpp transfer_test.cpp textural_test.cpp
  LIBS drilos::core TIMEOUT 120)
