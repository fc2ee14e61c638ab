# End-to-end checks: executables run on presets and shipped data

# drilos-simulate (core/coupling): rigid and coupled runs on a small text packing, and the
# bad-input errors (message on stderr, exit 1, no outputs left behind).
set(SIM_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(SIM_OUT ${CMAKE_CURRENT_BINARY_DIR}/simulate)
add_test(NAME simulate.rigid_text_packing
  COMMAND sh -c "rm -rf '${SIM_OUT}/rigid' && $<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --rigid --pc-first 500 --pc-last 12000 --pc-step 500 --out '${SIM_OUT}/rigid' --quiet && test -s '${SIM_OUT}/rigid/run.h5' && test $(wc -l < '${SIM_OUT}/rigid/curve.csv') -eq 25")
add_test(NAME simulate.coupled_text_packing
  COMMAND sh -c "rm -rf '${SIM_OUT}/coupled' && $<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --pc-list 3000,6000,9000,12000 --max-steps 3000 --young 6.7e6 --bond-strength 870 --out '${SIM_OUT}/coupled' --quiet && test $(wc -l < '${SIM_OUT}/coupled/curve.csv') -eq 5")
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
  PASS_REGULAR_EXPRESSION "error: --air-face: found 'top'.*rc=1")
add_test(NAME simulate.error_unknown_key
  COMMAND sh -c "$<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --rigid --config '${SIM_DATA}/typo.toml' --out '${SIM_OUT}/bad4'; echo rc=$?")
set_tests_properties(simulate.error_unknown_key PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*typo.toml.*drainage.pc_stpe.*unknown key.*rc=1")

# The pipeline (drilos run, drilos-sweep, drilos-report) on the ci preset: the whole chain,
# the report's content, resume after deleting the last stage's output, and bad input.
set(PIPE_OUT ${CMAKE_CURRENT_BINARY_DIR}/pipeline)
set(PIPE_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME pipeline.ci_whole_chain
  COMMAND sh -c "rm -rf '${PIPE_OUT}/ci' && $<TARGET_FILE:drilos> run --preset ci --out '${PIPE_OUT}/ci' --quiet && for f in packing.h5 packing_coated.h5 matrix/sweep/sweep.h5 matrix/forest.h5 matrix/train.json matrix/calibration.json matrix/resim/run.h5 matrix/resim/curve.csv coated/sweep/sweep.h5 coated/forest.h5 coated/calibration.toml coated/resim.toml report.md report.json timings.toml; do test -s '${PIPE_OUT}/ci/'$f || { echo missing $f; exit 1; }; done && sh '${CMAKE_CURRENT_SOURCE_DIR}/check_report.sh' '${PIPE_OUT}/ci'")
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
