# Unit tests of core/coupling
drilos_add_test(NAME test_coupling
  SOURCES bridge_test.cpp simulation_settings_test.cpp drainage_run_test.cpp observe_adapter_test.cpp
          boundary_conditions_test.cpp
  LIBS drilos::core
  TIMEOUT 300)

# --- observables (branch obs) ---
drilos_add_test(NAME test_observables
  SOURCES observables_test.cpp observables_network_test.cpp surface_layers_test.cpp
  LIBS drilos::core TIMEOUT 120)
# --- end observables ---
# The adapter test reads the coupling's internal header core/src/coupling/observe.hpp
target_include_directories(test_coupling PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
