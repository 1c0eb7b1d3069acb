losae_library(NAME sim_requests SOURCES place_target.cc DEPS losae::world losae::proto)
