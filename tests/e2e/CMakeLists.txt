# End-to-end checks: executables run on presets and shipped data

# --- calib: drilos-experiment and drilos-calibrate --------------------------------------
set(CALIB_E2E ${CMAKE_CURRENT_BINARY_DIR}/calib)
file(MAKE_DIRECTORY ${CALIB_E2E})
set(CALIB_DATA ${PROJECT_SOURCE_DIR}/data)
set(CALIB_SHARED ${PROJECT_SOURCE_DIR}/../shared)

# The shipped synthetic experiment reduces to empirical.csv with both treatments
add_test(NAME calib.experiment_shipped_synthetic
  COMMAND drilos-experiment ${CALIB_DATA}/synthetic_experiment/manifest.csv
          -o ${CALIB_E2E}/empirical.csv --samples ${CALIB_E2E}/samples.csv --curves ${CALIB_E2E}/curves)
set_tests_properties(calib.experiment_shipped_synthetic PROPERTIES
  PASS_REGULAR_EXPRESSION "matrix +40 +2\\.3[0-9]*e-05.*coated +40 +4\\.4[0-9]*e-06"
  FIXTURES_SETUP calib_empirical)
# Synthesis writes a fresh experiment
add_test(NAME calib.experiment_synthesize
  COMMAND drilos-experiment --synthesize ${CALIB_E2E}/synthetic --n-samples 5 --max-suction 7000)
set_tests_properties(calib.experiment_synthesize PROPERTIES PASS_REGULAR_EXPRESSION "10 samples")
# Bad input: a manifest without the tensiometer column
file(WRITE ${CALIB_E2E}/bad_manifest.csv "sample,treatment,laser,initial_height_mm\nm1,matrix,l.csv,10\n")
add_test(NAME calib.experiment_missing_column COMMAND drilos-experiment ${CALIB_E2E}/bad_manifest.csv -o ${CALIB_E2E}/x.csv)
set_tests_properties(calib.experiment_missing_column PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*bad_manifest.csv: header: .*expected a column 'tensiometer'")

# A forest trained on the shared reference sweep (test helper)
add_executable(calib_reference_forest calib_reference_forest.cpp)
target_link_libraries(calib_reference_forest PRIVATE drilos::ml drilos_warnings)
add_test(NAME calib.reference_forest
  COMMAND calib_reference_forest ${CALIB_SHARED}/data/rf/dem_n250_train.csv ${CALIB_E2E}/forest.h5)
set_tests_properties(calib.reference_forest PROPERTIES FIXTURES_SETUP calib_forest)

# Calibrate Table 2 (matrix) and the synthetic reduction, with the identifiability check
add_test(NAME calib.calibrate_table2_matrix
  COMMAND drilos-calibrate --forest ${CALIB_E2E}/forest.h5 --empirical ${CALIB_DATA}/empirical_table2.csv
          --source empirical --treatment matrix --bound x1=6e6:9e6 --bound x2=400:1000
          -o ${CALIB_E2E}/calibration.toml --json ${CALIB_E2E}/calibration.json --check-inside)
set_tests_properties(calib.calibrate_table2_matrix PROPERTIES
  FIXTURES_REQUIRED calib_forest PASS_REGULAR_EXPRESSION "x1 .*FLAT.*wrote")
add_test(NAME calib.calibrate_experiment_output
  COMMAND drilos-calibrate --forest ${CALIB_E2E}/forest.h5 --empirical ${CALIB_E2E}/empirical.csv
          --treatment matrix --bound x1=6e6:9e6 --bound x2=400:1000 -o ${CALIB_E2E}/calibration_exp.toml
          --micro-out ${CALIB_E2E}/micro.toml --micro-map x1=matrix.young --micro-map x2=matrix.bond_strength)
set_tests_properties(calib.calibrate_experiment_output PROPERTIES
  FIXTURES_REQUIRED "calib_forest;calib_empirical" PASS_REGULAR_EXPRESSION "three runs")
# Bad input: bound names other than the forest's inputs, inverted bounds, empirical mean 0
add_test(NAME calib.calibrate_wrong_names
  COMMAND drilos-calibrate --forest ${CALIB_E2E}/forest.h5 --empirical ${CALIB_DATA}/empirical_table2.csv
          --source empirical --treatment matrix --bound young=6e6:9e6 --bound x2=400:1000 -o ${CALIB_E2E}/x.toml)
set_tests_properties(calib.calibrate_wrong_names PROPERTIES
  FIXTURES_REQUIRED calib_forest PASS_REGULAR_EXPRESSION "error: .*forest.h5: bound 'young': found surrogate inputs \\{x1, x2\\}")
add_test(NAME calib.calibrate_inverted_bounds
  COMMAND drilos-calibrate --forest ${CALIB_E2E}/forest.h5 --empirical ${CALIB_DATA}/empirical_table2.csv
          --source empirical --treatment matrix --bound x1=9e6:6e6 --bound x2=400:1000 -o ${CALIB_E2E}/x.toml)
set_tests_properties(calib.calibrate_inverted_bounds PROPERTIES
  FIXTURES_REQUIRED calib_forest PASS_REGULAR_EXPRESSION "error: .*bound 'x1'.*lower < upper")
file(WRITE ${CALIB_E2E}/zero_mean.csv
  "source,treatment,n_samples,a_per_Pa,a_se_per_Pa,b_per_Pa,b_se_per_Pa,c,c_se,x_star_Pa,x_star_se_Pa\nexp,matrix,40,2e-5,1e-6,0,1e-8,0.03,1e-3,,\n")
add_test(NAME calib.calibrate_zero_empirical_mean
  COMMAND drilos-calibrate --forest ${CALIB_E2E}/forest.h5 --empirical ${CALIB_E2E}/zero_mean.csv
          --treatment matrix --bound x1=6e6:9e6 --bound x2=400:1000 -o ${CALIB_E2E}/x.toml)
set_tests_properties(calib.calibrate_zero_empirical_mean PROPERTIES
  FIXTURES_REQUIRED calib_forest PASS_REGULAR_EXPRESSION "error: .*empirical b.*non-zero")
add_test(NAME calib.calibrate_unmapped_micro_parameter
  COMMAND drilos-calibrate --forest ${CALIB_E2E}/forest.h5 --empirical ${CALIB_DATA}/empirical_table2.csv
          --source empirical --treatment matrix --bound x1=6e6:9e6 --bound x2=400:1000
          -o ${CALIB_E2E}/unmapped.toml --micro-out ${CALIB_E2E}/unmapped_micro.toml)
set_tests_properties(calib.calibrate_unmapped_micro_parameter PROPERTIES
  FIXTURES_REQUIRED calib_forest PASS_REGULAR_EXPRESSION "error: --micro-out: parameter 'x1'.*--micro-map x1=")
