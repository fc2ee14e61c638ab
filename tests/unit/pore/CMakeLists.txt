# Unit tests of core/pore
drilos_add_test(NAME test_pore
  SOURCES geometry_test.cpp move_test.cpp network_test.cpp wall_throat_test.cpp
  LIBS drilos::core TIMEOUT 120)
