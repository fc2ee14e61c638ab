# Unit tests of core/packing
drilos_add_test(NAME test_packing
  SOURCES relax_test.cpp generate_test.cpp packing_io_test.cpp packing_settings_test.cpp summary_test.cpp
          dem_ready_test.cpp packing_geometry_test.cpp spatial_order_test.cpp
  LIBS drilos::core
  TIMEOUT 120)
# relax_test reaches the internal compaction engine
target_include_directories(test_packing PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
