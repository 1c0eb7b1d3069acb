losae_library(NAME reasoning_core
              SOURCES embeddings.cc label_text.cc wordnet.cc scorer.cc offline_scorer.cc
              DEPS absl::status absl::statusor absl::strings absl::time absl::flat_hash_map)
