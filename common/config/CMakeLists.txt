losae_library(NAME config SOURCES flags.cc DEPS absl::status absl::statusor absl::strings absl::time)
