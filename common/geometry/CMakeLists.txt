losae_library(NAME geometry SOURCES se3.cc)
losae_library(NAME pose_v1 SOURCES pose_v1.cc DEPS losae::geometry losae::proto absl::strings)
