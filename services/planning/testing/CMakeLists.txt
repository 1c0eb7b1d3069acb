losae_library(NAME planning_testing SOURCES random_farm.cc DEPS losae::planning_core absl::strings)
