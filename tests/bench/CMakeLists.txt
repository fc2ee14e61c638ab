# Benchmarks: built with the project, run on demand (never as tests).
#   build/release/tests/bench/<name>
function(drilos_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS} drilos_warnings)
  target_compile_definitions(${B_NAME} PRIVATE
    DRILOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DRILOS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
endfunction()
drilos_add_bench(NAME bench_coupled SOURCES bench_coupled.cpp LIBS drilos::core)
drilos_add_bench(NAME bench_dem SOURCES bench_dem.cpp LIBS drilos::core)


# --- observables (branch obs) ---
drilos_add_bench(NAME bench_observables SOURCES bench_observables.cpp LIBS drilos::core)
# --- end observables ---

drilos_add_bench(NAME bench_calibrate SOURCES bench_calibrate.cpp LIBS drilos::calib)
drilos_add_bench(NAME bench_forest SOURCES bench_forest.cpp LIBS drilos::ml)

drilos_add_bench(NAME bench_pore SOURCES bench_pore.cpp LIBS drilos::core)
