# End-to-end checks: executables run on presets and shipped data

# drilos-simulate (core/coupling): rigid and coupled runs on a small text packing, and the
# bad-input errors (message on stderr, exit 1, no outputs left behind).
set(SIM_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(SIM_OUT ${CMAKE_CURRENT_BINARY_DIR}/simulate)
add_test(NAME simulate.rigid_text_packing
  COMMAND sh -c "rm -rf '${SIM_OUT}/rigid' && $<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --rigid --pc-first 500 --pc-last 12000 --pc-step 500 --out '${SIM_OUT}/rigid' --quiet && test -s '${SIM_OUT}/rigid/run.h5' && test $(wc -l < '${SIM_OUT}/rigid/curve.csv') -eq 25")
add_test(NAME simulate.coupled_text_packing
  COMMAND sh -c "rm -rf '${SIM_OUT}/coupled' && $<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --pc-list 500,1000,2000 --max-steps 3000 --young 1e6 --bond-strength 1e6 --out '${SIM_OUT}/coupled' --quiet && test $(wc -l < '${SIM_OUT}/coupled/curve.csv') -eq 4")
add_test(NAME simulate.error_non_increasing_pc
  COMMAND sh -c "$<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --rigid --pc-list 100,300,200 --out '${SIM_OUT}/bad1'; echo rc=$?; test ! -e '${SIM_OUT}/bad1/run.h5' && echo no-output")
set_tests_properties(simulate.error_non_increasing_pc PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*pc.*rc=1.*no-output")
add_test(NAME simulate.error_empty_packing
  COMMAND sh -c "$<TARGET_FILE:drilos-simulate> '${SIM_DATA}/empty_packing.txt' --rigid --out '${SIM_OUT}/bad2'; echo rc=$?")
set_tests_properties(simulate.error_empty_packing PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*empty_packing.txt.*rc=1")
add_test(NAME simulate.error_no_reservoir_face
  COMMAND sh -c "$<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --rigid --air-face top --out '${SIM_OUT}/bad3'; echo rc=$?")
set_tests_properties(simulate.error_no_reservoir_face PROPERTIES
  PASS_REGULAR_EXPRESSION "error: --air-faces?: found 'top'.*rc=1")
add_test(NAME simulate.error_unknown_key
  COMMAND sh -c "$<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --rigid --config '${SIM_DATA}/typo.toml' --out '${SIM_OUT}/bad4'; echo rc=$?")
set_tests_properties(simulate.error_unknown_key PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*typo.toml.*drainage.pc_stpe.*unknown key.*rc=1")
add_test(NAME simulate.error_negative_fluid_update
  COMMAND sh -c "$<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --fluid-update -0.5 --out '${SIM_OUT}/bad5'; echo rc=$?; test ! -e '${SIM_OUT}/bad5/run.h5' && echo no-output")
set_tests_properties(simulate.error_negative_fluid_update PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*fluid_update_displacement.*found -0.5.*rc=1.*no-output")

# drilos-pack: the ci preset, determinism, and bad input (message, exit status, no output)
foreach(case ok unknown_key mistyped bad_value no_preset)
  add_test(NAME e2e.pack.${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pack_e2e.sh $<TARGET_FILE:drilos-pack> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/pack_${case} ${case})
  set_tests_properties(e2e.pack.${case} PROPERTIES TIMEOUT 120 LABELS e2e)
endforeach()
# --- calib: drilos-experiment and drilos-calibrate --------------------------------------
set(CALIB_E2E ${CMAKE_CURRENT_BINARY_DIR}/calib)
file(MAKE_DIRECTORY ${CALIB_E2E})
set(CALIB_DATA ${PROJECT_SOURCE_DIR}/data)
set(RF_DATA ${PROJECT_SOURCE_DIR}/tests/data/rf)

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

# A forest trained by drilos-train on the reference sweep tests/data/rf (paper settings)
add_test(NAME calib.reference_forest
  COMMAND drilos-train ${RF_DATA}/dem_n250_train.csv --inputs x1,x2 --outputs y_a,y_b,y_c
          -o ${CALIB_E2E}/forest.h5)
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
# drilos-train on the reference CSVs (scikit-learn: R² 0.989 / 0.984 / 0.922)
add_test(NAME e2e_train_reference_csv
  COMMAND drilos-train ${RF_DATA}/dem_n250_train.csv --inputs x1,x2 --outputs y_a,y_b,y_c
          --test ${RF_DATA}/dem_n250_test.csv -o ${CMAKE_CURRENT_BINARY_DIR}/train_n250/forest.h5
          --report ${CMAKE_CURRENT_BINARY_DIR}/train_n250/report.json)
set_tests_properties(e2e_train_reference_csv PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "output y_a: test R2 0\\.9[89][0-9]*, OOB.*output y_b: test R2 0\\.9[89].*output y_c: test R2 0\\.9[2-9].*forest written to")
# Its report and forest exist and name the outputs
add_test(NAME e2e_train_report_written
  COMMAND sh -c "grep -A1 '\"test_r2\": {' report.json | grep -q '\"y_a\": ' && grep -q importance_permutation report.json && test -s forest.h5"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/train_n250)
set_tests_properties(e2e_train_report_written PROPERTIES DEPENDS e2e_train_reference_csv)
# Unknown column: clear error, exit 1, no forest or report left behind
add_test(NAME e2e_train_unknown_column_fails_cleanly
  COMMAND sh -c "rm -f bad.h5 bad.json; $<TARGET_FILE:drilos-train> ${RF_DATA}/dem_n250_train.csv --inputs x1,x9 --outputs y_a -o bad.h5 --report bad.json; rc=$?; test $rc -eq 1 && test ! -e bad.h5 && test ! -e bad.json"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME e2e_train_unknown_column_message
  COMMAND drilos-train ${RF_DATA}/dem_n250_train.csv --inputs x1,x9 --outputs y_a -o ${CMAKE_CURRENT_BINARY_DIR}/bad2.h5)
set_tests_properties(e2e_train_unknown_column_message PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*dem_n250_train.csv: input column 'x9': found no such column")
# max_depth 0 is refused
add_test(NAME e2e_train_max_depth_zero_fails
  COMMAND drilos-train ${RF_DATA}/dem_n250_train.csv --inputs x1,x2 --outputs y_a --max-depth 0
          -o ${CMAKE_CURRENT_BINARY_DIR}/bad3.h5)
set_tests_properties(e2e_train_max_depth_zero_fails PROPERTIES PASS_REGULAR_EXPRESSION "error: .*max_depth")
# The pipeline (drilos run, drilos-sweep, drilos-report) on the ci preset: the whole chain,
# the report's content, resume after deleting the last stage's output, and bad input.
set(PIPE_OUT ${CMAKE_CURRENT_BINARY_DIR}/pipeline)
set(PIPE_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME pipeline.ci_whole_chain
  COMMAND sh -c "rm -rf '${PIPE_OUT}/ci' && $<TARGET_FILE:drilos> run --preset ci --out '${PIPE_OUT}/ci' --quiet && for f in packing.h5 packing_coated.h5 matrix/sweep/sweep.h5 matrix/forest.h5 matrix/train.json matrix/calibration.json matrix/resim/run.h5 matrix/resim/curve.csv matrix/resim_plus_se/curve.csv matrix/resim_minus_se/run.h5 coated/resim_plus_se/curve.csv coated/resim_minus_se/curve.csv coated/sweep/sweep.h5 coated/forest.h5 coated/calibration.toml coated/resim.toml report.md report.json timings.toml; do test -s '${PIPE_OUT}/ci/'$f || { echo missing $f; exit 1; }; done && sh '${CMAKE_CURRENT_SOURCE_DIR}/check_report.sh' '${PIPE_OUT}/ci'")
set_tests_properties(pipeline.ci_whole_chain PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "report ok")
# Resume: delete the report, rerun: every other stage is skipped, the report comes back
add_test(NAME pipeline.ci_resume_after_deleting_report
  COMMAND sh -c "rm -f '${PIPE_OUT}/ci/report.md' '${PIPE_OUT}/ci/report.json' && $<TARGET_FILE:drilos> run --preset ci --out '${PIPE_OUT}/ci' --quiet && test -s '${PIPE_OUT}/ci/report.md' && sh '${CMAKE_CURRENT_SOURCE_DIR}/check_report.sh' '${PIPE_OUT}/ci'")
set_tests_properties(pipeline.ci_resume_after_deleting_report PROPERTIES DEPENDS pipeline.ci_whole_chain
  PASS_REGULAR_EXPRESSION "matrix sweep: done already, skipped.*coated resimulate: done already, skipped.*report: [0-9.]+ s.*report ok")
# drilos-report alone on the same folder
add_test(NAME pipeline.report_alone
  COMMAND sh -c "$<TARGET_FILE:drilos-report> '${PIPE_OUT}/ci' --no-figures && grep -q 'R² test' '${PIPE_OUT}/ci/report.md' && echo ok")
set_tests_properties(pipeline.report_alone PROPERTIES DEPENDS pipeline.ci_resume_after_deleting_report PASS_REGULAR_EXPRESSION "ok")
# Bad input: unknown key in [sweep], inverted range, missing packing
add_test(NAME pipeline.error_unknown_sweep_key
  COMMAND sh -c "$<TARGET_FILE:drilos> run --preset '${PIPE_DATA}/sweep_typo.toml' --out '${PIPE_OUT}/bad1'; echo rc=$?")
set_tests_properties(pipeline.error_unknown_sweep_key PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*sweep_typo.toml.*sweep.n_simulation.*unknown key.*rc=1")
add_test(NAME pipeline.error_inverted_range
  COMMAND sh -c "$<TARGET_FILE:drilos-sweep> '${PIPE_DATA}/fcc_small.txt' --config '${PIPE_DATA}/sweep_inverted.toml' --out '${PIPE_OUT}/bad2'; echo rc=$?; test ! -e '${PIPE_OUT}/bad2/sweep.h5' && echo no-output")
set_tests_properties(pipeline.error_inverted_range PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*sweep_inverted.toml.*sweep.coating.bond_strength_max.*expected.*rc=1.*no-output")
add_test(NAME pipeline.error_missing_packing
  COMMAND sh -c "$<TARGET_FILE:drilos-sweep> '${PIPE_OUT}/no_such_packing.h5' --config ci --out '${PIPE_OUT}/bad3'; echo rc=$?")
set_tests_properties(pipeline.error_missing_packing PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*no_such_packing.h5.*no such file.*rc=1")
add_test(NAME pipeline.error_unknown_stage
  COMMAND sh -c "$<TARGET_FILE:drilos> run --preset ci --only fit --out '${PIPE_OUT}/bad4'; echo rc=$?")
set_tests_properties(pipeline.error_unknown_stage PROPERTIES PASS_REGULAR_EXPRESSION "error: .*--only.*'fit'.*rc=1")

# Multi-node sweeps on MPI (sweep_mpi.hpp): `mpirun -np 2 --oversubscribe` against the thread
# pool (--jobs 2), byte for byte, on the ci settings; a job stopped part-way resumes with
# another number of ranks; `drilos run` under mpirun gives the thread pool's files.
# Skipped, with a message, where CMake found no MPI.
set(MPI_OUT ${CMAKE_CURRENT_BINARY_DIR}/mpi)
if(DRILOS_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  # mpirun refuses root unless told; --oversubscribe: more ranks than cores is fine here
  set(MPIROOT "R=; [ \"$(id -u)\" = 0 ] && R=--allow-run-as-root;")
  set(MPIEXEC "'${MPIEXEC_EXECUTABLE}' $R --oversubscribe ${MPIEXEC_NUMPROC_FLAG}")
  # Under the sanitizers the ranks run without LeakSanitizer: OpenMPI leaks at MPI_Finalize
  # from plugins it has unloaded by then, whose frames LSan shows as <unknown module> and no
  # suppression can name (tests/sanitizers/lsan.supp). ASan and UBSan still check the ranks,
  # and the thread-pool runs of the same sweeps and chains keep the leak check.
  if(DRILOS_SANITIZE)
    set(MPIEXEC "env ASAN_OPTIONS=detect_leaks=0 ${MPIEXEC}")
  endif()
  set(MPIRUN "${MPIROOT} ${MPIEXEC}")
  set(SWEEP_ARGS "'${PIPE_DATA}/fcc_small.txt' --config ci -n 6 --quiet")
  add_test(NAME pipeline.mpi_sweep_on_two_ranks_equals_thread_pool
    COMMAND sh -c "rm -rf '${MPI_OUT}/pool' '${MPI_OUT}/ranks' && $<TARGET_FILE:drilos-sweep> ${SWEEP_ARGS} --jobs 2 --out '${MPI_OUT}/pool' && ${MPIRUN} 2 $<TARGET_FILE:drilos-sweep> ${SWEEP_ARGS} --jobs 1 --out '${MPI_OUT}/ranks' && cmp '${MPI_OUT}/pool/sweep.h5' '${MPI_OUT}/ranks/sweep.h5' && echo identical")
  set_tests_properties(pipeline.mpi_sweep_on_two_ranks_equals_thread_pool PROPERTIES TIMEOUT 120
    FIXTURES_SETUP mpi_pool PASS_REGULAR_EXPRESSION "6/6 finished \\(6 now\\).*6/6 finished \\(6 now\\).*identical")
  add_test(NAME pipeline.mpi_sweep_stopped_on_two_ranks_resumes_on_three
    COMMAND sh -c "rm -rf '${MPI_OUT}/resume' && ${MPIRUN} 2 $<TARGET_FILE:drilos-sweep> ${SWEEP_ARGS} --jobs 1 --stop-after 3 --out '${MPI_OUT}/resume' && test ! -e '${MPI_OUT}/resume/sweep.h5' && ${MPIRUN} 3 $<TARGET_FILE:drilos-sweep> ${SWEEP_ARGS} --jobs 1 --out '${MPI_OUT}/resume' && cmp '${MPI_OUT}/pool/sweep.h5' '${MPI_OUT}/resume/sweep.h5' && echo identical")
  set_tests_properties(pipeline.mpi_sweep_stopped_on_two_ranks_resumes_on_three PROPERTIES TIMEOUT 120
    FIXTURES_REQUIRED mpi_pool PASS_REGULAR_EXPRESSION "3/6 finished \\(3 now\\).*incomplete.*6/6 finished \\(3 now\\).*identical")
  # The whole ci chain: two ranks of one job each against the thread pool with two jobs
  # (both with the relative --out run, from two folders: the files record their paths)
  # (calibration.toml records the calibration's wall and CPU times: compared without those lines)
  set(CI_FILES "packing.h5 packing_coated.h5 matrix/sweep/sweep.h5 coated/sweep/sweep.h5 matrix/forest.h5 coated/forest.h5 matrix/calibrated_micro.toml")
  add_test(NAME pipeline.mpi_run_ci_on_two_ranks_equals_thread_pool
    COMMAND sh -c "rm -rf '${MPI_OUT}/run_pool' '${MPI_OUT}/run_ranks' && mkdir -p '${MPI_OUT}/run_pool' '${MPI_OUT}/run_ranks' && cd '${MPI_OUT}/run_pool' && $<TARGET_FILE:drilos> run --preset ci --jobs 2 --out run --quiet >/dev/null && cd '${MPI_OUT}/run_ranks' && ${MPIRUN} 2 $<TARGET_FILE:drilos> run --preset ci --jobs 1 --out run --quiet && for f in ${CI_FILES}; do cmp '${MPI_OUT}/run_pool/run/'$f '${MPI_OUT}/run_ranks/run/'$f || exit 1; done && for s in matrix coated; do for d in run_pool run_ranks; do grep -v 'seconds = ' '${MPI_OUT}/'$d/run/$s/calibration.toml > '${MPI_OUT}/'$d.$s.toml; done; cmp '${MPI_OUT}/run_pool.'$s.toml '${MPI_OUT}/run_ranks.'$s.toml || exit 1; done && echo identical")
  set_tests_properties(pipeline.mpi_run_ci_on_two_ranks_equals_thread_pool PROPERTIES TIMEOUT 600
    PASS_REGULAR_EXPRESSION "coated sweep: [0-9]+ ok.*report: .*identical")
  # An error on rank 0 (no packing) ends every rank: exit 1 with the message, no hang
  add_test(NAME pipeline.mpi_error_on_rank_zero_ends_all_ranks
    COMMAND sh -c "${MPIROOT} timeout 120 ${MPIEXEC} 2 $<TARGET_FILE:drilos-sweep> '${MPI_OUT}/no_such_packing.h5' --config ci --out '${MPI_OUT}/bad'; echo rc=$?")
  set_tests_properties(pipeline.mpi_error_on_rank_zero_ends_all_ranks PROPERTIES TIMEOUT 150
    PASS_REGULAR_EXPRESSION "error: .*no_such_packing.h5.*no such file.*rc=1")
else()
  add_test(NAME pipeline.mpi_skipped
    COMMAND sh -c "echo 'MPI not installed (libopenmpi-dev, openmpi-bin; sh scripts/install-deps.sh): the MPI sweep tests are skipped'; exit 77")
  set_tests_properties(pipeline.mpi_skipped PROPERTIES SKIP_RETURN_CODE 77)
endif()
# Reliability probes (issue 13): full disks, flag merging, early validation, input geometry,
# refused numbers, named library errors, warnings (tests/e2e/reliability_e2e.sh)
foreach(case full_disk_pack full_disk_simulate full_disk_train full_disk_run only_pack pc_flags_merge_key_by_key
             pc_steps_error_names_file early_validation_empirical early_validation_treatment millimetre_packing
             duplicate_sphere bad_numbers_refused filesystem_error_named constant_output_warned
             calibration_bounds_outside_training)
  add_test(NAME reliability.${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/reliability_e2e.sh $<TARGET_FILE_DIR:drilos> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/reliability_${case} ${case})
  set_tests_properties(reliability.${case} PROPERTIES TIMEOUT 120 LABELS e2e PASS_REGULAR_EXPRESSION "ok \\(${case}\\)")
endforeach()
# Stage identity: a copy of the ci folder rerun with a changed key. [train] n_trees redoes the
# matrix train (naming the key) and the stages after it, the sweep is kept (the coated sweep
# too when the new calibration gives the same matrix values; else it is refused, naming
# them). A changed [packing] seed is refused before any work, naming the key and the sweep.
add_test(NAME pipeline.changed_train_key_redoes_train
  COMMAND sh -c "rm -rf '${PIPE_OUT}/ci_trees' && cp -r '${PIPE_OUT}/ci' '${PIPE_OUT}/ci_trees' && sed 's/^n_trees = 50$/n_trees = 10/' '${PROJECT_SOURCE_DIR}/data/presets/ci.toml' > '${PIPE_OUT}/trees.toml' && $<TARGET_FILE:drilos> run --preset '${PIPE_OUT}/trees.toml' --out '${PIPE_OUT}/ci_trees' --quiet 2>&1; echo rc=$?; grep -q '^train.n_trees = 10$' '${PIPE_OUT}/ci_trees/identity/matrix_train.toml' && echo identity-updated")
set_tests_properties(pipeline.changed_train_key_redoes_train PROPERTIES DEPENDS pipeline.report_alone TIMEOUT 300
  PASS_REGULAR_EXPRESSION "matrix sweep: done already, skipped.*matrix train: changed since [^\n]*train.n_trees: 50 → 10[^\n]*: redone.*matrix calibrate: [0-9.]+ s.*rc=.*identity-updated")
# Range finding's probes reused as sweep draws: on the ci folder with [sweep.range_finding]
# (one round), each stage's sweep samples 10 - 5 draws and takes the 5 probes
add_test(NAME pipeline.range_finding_probes_are_sweep_draws
  COMMAND sh -c "rm -rf '${PIPE_OUT}/ci_reuse' && cp -r '${PIPE_OUT}/ci' '${PIPE_OUT}/ci_reuse' && rm -rf '${PIPE_OUT}/ci_reuse/matrix/sweep' '${PIPE_OUT}/ci_reuse/coated/sweep' && { cat '${PROJECT_SOURCE_DIR}/data/presets/ci.toml'; printf '[sweep.range_finding]\\nenabled = true\\nmax_rounds = 0\\nreuse_probes = true\\n'; } > '${PIPE_OUT}/reuse.toml' && $<TARGET_FILE:drilos> run --preset '${PIPE_OUT}/reuse.toml' --out '${PIPE_OUT}/ci_reuse' --only ranges --quiet 2>&1 && $<TARGET_FILE:drilos> run --preset '${PIPE_OUT}/reuse.toml' --out '${PIPE_OUT}/ci_reuse' --only sweep --quiet 2>&1")
set_tests_properties(pipeline.range_finding_probes_are_sweep_draws PROPERTIES DEPENDS pipeline.report_alone TIMEOUT 400
  PASS_REGULAR_EXPRESSION "matrix sweep: [0-9]+ ok, [0-9]+ failed, 5 simulated now \\(5 draws, latin_hypercube, 5 range-finding probes reused\\).*coated sweep: [0-9]+ ok, [0-9]+ failed, 5 simulated now \\(5 draws, latin_hypercube, 5 range-finding probes reused\\)")
# One code path per stage: drilos-train and drilos-calibrate run by hand on the ci folder's
# matrix sweep and forest write drilos run's files (forest and micro file byte for byte, the
# TOML and JSON reports but for their time lines)
foreach(stage train calibrate)
  add_test(NAME pipeline.drilos_run_${stage}_files_equal_drilos_${stage}_files
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/one_path_e2e.sh $<TARGET_FILE_DIR:drilos> ${PIPE_OUT}/ci
            ${PIPE_OUT}/one_path_${stage} ${stage})
  set_tests_properties(pipeline.drilos_run_${stage}_files_equal_drilos_${stage}_files PROPERTIES DEPENDS pipeline.report_alone
    TIMEOUT 120 PASS_REGULAR_EXPRESSION "ok \\(${stage}\\)")
endforeach()
add_test(NAME pipeline.changed_packing_seed_is_refused
  COMMAND sh -c "rm -rf '${PIPE_OUT}/ci_seed' && cp -r '${PIPE_OUT}/ci' '${PIPE_OUT}/ci_seed' && sed 's/^seed = 1$/seed = 7/' '${PROJECT_SOURCE_DIR}/data/presets/ci.toml' > '${PIPE_OUT}/seed7.toml' && $<TARGET_FILE:drilos> run --preset '${PIPE_OUT}/seed7.toml' --out '${PIPE_OUT}/ci_seed' --quiet 2>&1; echo rc=$?; cmp -s '${PIPE_OUT}/ci/packing.h5' '${PIPE_OUT}/ci_seed/packing.h5' && echo packing-kept")
set_tests_properties(pipeline.changed_packing_seed_is_refused PROPERTIES DEPENDS pipeline.report_alone TIMEOUT 120
  PASS_REGULAR_EXPRESSION "error: [^\n]*ci_seed/matrix/sweep: found simulations of the packing made before its settings changed \\(packing.seed: 1 → 7\\).*rc=1.*packing-kept")
# Every executable answers --version (exit 0, the version string on stdout)
add_test(NAME e2e.every_executable_answers_version
  COMMAND sh -c "for e in drilos drilos-pack drilos-simulate drilos-sweep drilos-report drilos-train drilos-calibrate drilos-experiment; do v=$('$<TARGET_FILE_DIR:drilos>'/$e --version) || { echo \"$e --version failed\"; exit 1; }; echo \"$v\" | grep -q '[0-9]\\.[0-9]' || { echo \"$e: no version in: $v\"; exit 1; }; done; echo all-versions"
  )
set_tests_properties(e2e.every_executable_answers_version PROPERTIES PASS_REGULAR_EXPRESSION "all-versions")

drilos_test_properties()
