find_package(civetweb CONFIG REQUIRED)
losae_executable(NAME losae-fake-llm SOURCES main.cc
                 DEPS losae::reasoning_core losae::config losae::logging civetweb::civetweb
                      nlohmann_json::nlohmann_json absl::strings absl::time Threads::Threads)
