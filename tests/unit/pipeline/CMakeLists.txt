# Unit tests of the pipeline stages (sweep drawing, resume, jobs, failures)
drilos_add_test(NAME test_pipeline SOURCES sweep_test.cpp range_finding_test.cpp identity_test.cpp report_evidence_test.cpp LIBS drilos::pipeline TIMEOUT 300)
