add_subdirectory(core)
add_subdirectory(service)
losae_executable(NAME losae-perception INSTALL SOURCES main.cc
                 DEPS losae::perception_service losae::runtime losae::config losae::logging)
add_subdirectory(testing)
