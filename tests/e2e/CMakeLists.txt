# End-to-end checks: executables run on presets and shipped data

# drilos-pack: the ci preset, determinism, and bad input (message, exit status, no output)
foreach(case ok unknown_key mistyped bad_value no_preset)
  add_test(NAME e2e.pack.${case}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pack_e2e.sh $<TARGET_FILE:drilos-pack> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/pack_${case} ${case})
  set_tests_properties(e2e.pack.${case} PROPERTIES TIMEOUT 120 LABELS e2e)
endforeach()
