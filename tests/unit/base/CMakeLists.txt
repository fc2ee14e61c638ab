drilos_add_test(NAME test_base
  SOURCES h5_test.cpp toml_config_test.cpp random_test.cpp reliability_test.cpp
  LIBS drilos::base)
