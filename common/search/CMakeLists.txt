losae_library(NAME search_policy SOURCES search_policy.cc time_left.cc DEPS absl::status absl::statusor PRIVATE_DEPS absl::strings)
