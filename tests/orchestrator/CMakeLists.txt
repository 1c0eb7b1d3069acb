losae_test(NAME orchestrator_memory_store_test SOURCES memory_store_test.cc
           DEPS losae::orchestrator_core losae::test_support LABEL unit)
# The same tests against a real PostgreSQL server the binary starts (initdb, pg_ctl on loopback).
add_test(NAME orchestrator_memory_store_postgresql_test COMMAND orchestrator_memory_store_test)
set_tests_properties(orchestrator_memory_store_postgresql_test PROPERTIES
                     LABELS integration TIMEOUT 180 ENVIRONMENT LOSAE_TEST_STORE=postgresql)
losae_test(NAME orchestrator_episode_runner_test SOURCES episode_runner_test.cc
           DEPS losae::orchestrator_core LABEL unit)
losae_test(NAME orchestrator_page_token_test SOURCES page_token_test.cc
           DEPS losae::orchestrator_core LABEL unit)
losae_test(NAME orchestrator_odometer_test SOURCES odometer_test.cc
           DEPS losae::orchestrator_core LABEL unit)
losae_test(NAME orchestrator_service_test SOURCES orchestrator_service_test.cc
           DEPS losae::orchestrator_service LABEL integration)
losae_test(NAME orchestrator_memory_update_test SOURCES memory_update_test.cc
           DEPS losae::memory_update LABEL unit)
