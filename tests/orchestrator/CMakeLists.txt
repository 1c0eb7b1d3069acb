losae_test(NAME orchestrator_memory_store_test SOURCES memory_store_test.cc
           DEPS losae::orchestrator_core LABEL unit)
losae_test(NAME orchestrator_episode_runner_test SOURCES episode_runner_test.cc
           DEPS losae::orchestrator_core LABEL unit)
losae_test(NAME orchestrator_page_token_test SOURCES page_token_test.cc
           DEPS losae::orchestrator_core LABEL unit)
losae_test(NAME orchestrator_odometer_test SOURCES odometer_test.cc
           DEPS losae::orchestrator_core LABEL unit)
