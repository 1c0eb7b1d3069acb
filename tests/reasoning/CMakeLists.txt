losae_test(NAME offline_scorer_test SOURCES offline_scorer_test.cc
           DEPS losae::reasoning_core losae::world LABEL unit)
losae_test(NAME llm_client_test SOURCES llm_client_test.cc
           DEPS losae::reasoning_core nlohmann_json::nlohmann_json LABEL unit)
target_compile_definitions(llm_client_test PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
losae_test(NAME dev_set_test SOURCES dev_set_test.cc
           DEPS losae::reasoning_dev_set losae::reasoning_dev_layouts losae::reasoning_core losae::world
                LABEL unit)
target_compile_definitions(dev_set_test PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
losae_test(NAME label_resolver_test SOURCES label_resolver_test.cc DEPS losae::reasoning_core
           LABEL unit)
