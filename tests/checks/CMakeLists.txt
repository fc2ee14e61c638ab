# Repository checks (POSIX sh): no test or build file reaches outside the repository.
add_test(NAME repo.no_paths_outside_repository
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_external_paths.sh ${PROJECT_SOURCE_DIR})
add_test(NAME repo.no_paths_outside_repository_check_catches_planted_paths
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_external_paths.sh --self-test)
set_tests_properties(repo.no_paths_outside_repository repo.no_paths_outside_repository_check_catches_planted_paths
  PROPERTIES LABELS repo TIMEOUT 60)
