# Unit tests of core/coupling

# --- observables (branch obs) ---
drilos_add_test(NAME test_observables
  SOURCES observables_test.cpp observables_network_test.cpp
  LIBS drilos::core TIMEOUT 120)
# --- end observables ---
