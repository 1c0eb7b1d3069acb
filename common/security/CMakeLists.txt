losae_library(NAME security SOURCES access.cc
              DEPS absl::status absl::statusor absl::strings absl::time)
