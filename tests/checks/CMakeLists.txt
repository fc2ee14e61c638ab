# Repository checks (POSIX sh): nothing refers outside the repository; doc citations resolve.
add_test(NAME repo.no_paths_outside_repository
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_external_paths.sh ${PROJECT_SOURCE_DIR})
add_test(NAME repo.no_paths_outside_repository_check_catches_planted_paths
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_external_paths.sh --self-test)
set_tests_properties(repo.no_paths_outside_repository repo.no_paths_outside_repository_check_catches_planted_paths
  PROPERTIES LABELS repo TIMEOUT 60)
# Every documentation citation in the code (docs/<page>.md §N) resolves
add_test(NAME repo.doc_citations_resolve
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/doc_citations.sh ${PROJECT_SOURCE_DIR})
add_test(NAME repo.doc_citations_check_catches_broken_citations
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/doc_citations.sh --self-test)
set_tests_properties(repo.doc_citations_resolve repo.doc_citations_check_catches_broken_citations
  PROPERTIES LABELS repo TIMEOUT 60)
