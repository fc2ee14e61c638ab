# End-to-end checks: executables run on presets and shipped data

# drilos-train on the shared reference CSVs (scikit-learn: R² 0.989 / 0.984 / 0.922)
set(DRILOS_RF_DATA ${PROJECT_SOURCE_DIR}/../shared/data/rf)
add_test(NAME e2e_train_shared_csv
  COMMAND drilos-train ${DRILOS_RF_DATA}/dem_n250_train.csv --inputs x1,x2 --outputs y_a,y_b,y_c
          --test ${DRILOS_RF_DATA}/dem_n250_test.csv -o ${CMAKE_CURRENT_BINARY_DIR}/train_n250/forest.h5
          --report ${CMAKE_CURRENT_BINARY_DIR}/train_n250/report.json)
set_tests_properties(e2e_train_shared_csv PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "output y_a: test R2 0\\.9[89][0-9]*, OOB.*output y_b: test R2 0\\.9[89].*output y_c: test R2 0\\.9[2-9].*forest written to")
# Its report and forest exist and name the outputs
add_test(NAME e2e_train_report_written
  COMMAND sh -c "grep -q '\"test_r2\": {\"y_a\"' report.json && grep -q importance_permutation report.json && test -s forest.h5"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/train_n250)
set_tests_properties(e2e_train_report_written PROPERTIES DEPENDS e2e_train_shared_csv)
# Unknown column: clear error, exit 1, no forest or report left behind
add_test(NAME e2e_train_unknown_column_fails_cleanly
  COMMAND sh -c "rm -f bad.h5 bad.json; $<TARGET_FILE:drilos-train> ${DRILOS_RF_DATA}/dem_n250_train.csv --inputs x1,x9 --outputs y_a -o bad.h5 --report bad.json; rc=$?; test $rc -eq 1 && test ! -e bad.h5 && test ! -e bad.json"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME e2e_train_unknown_column_message
  COMMAND drilos-train ${DRILOS_RF_DATA}/dem_n250_train.csv --inputs x1,x9 --outputs y_a -o ${CMAKE_CURRENT_BINARY_DIR}/bad2.h5)
set_tests_properties(e2e_train_unknown_column_message PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*dem_n250_train.csv: input column 'x9': found no such column")
# max_depth 0 is refused
add_test(NAME e2e_train_max_depth_zero_fails
  COMMAND drilos-train ${DRILOS_RF_DATA}/dem_n250_train.csv --inputs x1,x2 --outputs y_a --max-depth 0
          -o ${CMAKE_CURRENT_BINARY_DIR}/bad3.h5)
set_tests_properties(e2e_train_max_depth_zero_fails PROPERTIES PASS_REGULAR_EXPRESSION "error: .*max_depth")
