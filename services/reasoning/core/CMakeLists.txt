losae_library(NAME reasoning_core
              SOURCES embeddings.cc label_text.cc wordnet.cc scorer.cc offline_scorer.cc
                      request_validation.cc http_curl.cc retry.cc openai_scorer.cc score_cache.cc
                      fallback_scorer.cc scorer_factory.cc label_resolver.cc
              DEPS absl::status absl::statusor absl::strings absl::time absl::flat_hash_map
              PRIVATE_DEPS CURL::libcurl nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads)
