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
  PASS_REGULAR_EXPRESSION "error: --air-face: found 'top'.*rc=1")
add_test(NAME simulate.error_unknown_key
  COMMAND sh -c "$<TARGET_FILE:drilos-simulate> '${SIM_DATA}/fcc_small.txt' --rigid --config '${SIM_DATA}/typo.toml' --out '${SIM_OUT}/bad4'; echo rc=$?")
set_tests_properties(simulate.error_unknown_key PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*typo.toml.*drainage.pc_stpe.*unknown key.*rc=1")
