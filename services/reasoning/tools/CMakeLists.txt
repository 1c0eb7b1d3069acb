losae_executable(NAME losae-embeddings-convert INSTALL SOURCES convert_embeddings.cc
                 DEPS losae::reasoning_core losae::config nlohmann_json::nlohmann_json)
losae_library(NAME reasoning_dev_set SOURCES dev_set.cc
              DEPS losae::reasoning_core PRIVATE_DEPS nlohmann_json::nlohmann_json)
losae_library(NAME reasoning_dev_layouts SOURCES dev_layouts.cc
              DEPS losae::reasoning_dev_set losae::world PRIVATE_DEPS absl::strings)
losae_executable(NAME losae-tune-offline SOURCES tune_offline.cc
                 DEPS losae::reasoning_dev_set losae::reasoning_dev_layouts losae::reasoning_core
                      losae::search_policy losae::planning_core losae::config)
target_compile_definitions(losae-tune-offline PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
