losae_executable(NAME losae-embeddings-convert SOURCES convert_embeddings.cc
                 DEPS losae::reasoning_core losae::config nlohmann_json::nlohmann_json)
