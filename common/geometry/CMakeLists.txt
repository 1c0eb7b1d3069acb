losae_library(NAME geometry SOURCES se3.cc)
