losae_test(NAME orchestrator_memory_store_test SOURCES memory_store_test.cc
           DEPS losae::orchestrator_core LABEL unit)
