losae_test(NAME offline_scorer_test SOURCES offline_scorer_test.cc
           DEPS losae::reasoning_core losae::world LABEL unit)
losae_test(NAME llm_client_test SOURCES llm_client_test.cc DEPS losae::reasoning_core LABEL unit)
