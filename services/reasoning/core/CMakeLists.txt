# How labels are read and validated: what the orchestrator's adapter needs of reasoning, apart from
# the scorers.
find_package(ICU REQUIRED COMPONENTS uc)
losae_library(NAME label_text SOURCES label_text.cc DEPS absl::status absl::statusor absl::strings
              PRIVATE_DEPS ICU::uc)
losae_library(NAME reasoning_core
              SOURCES embeddings.cc wordnet.cc scorer.cc offline_scorer.cc
                      request_validation.cc http_curl.cc retry.cc openai_scorer.cc score_cache.cc
                      fallback_scorer.cc scorer_factory.cc label_resolver.cc
              DEPS losae::label_text absl::status absl::statusor absl::strings absl::time
                   absl::flat_hash_map
              PRIVATE_DEPS CURL::libcurl nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads)
