add_subdirectory(core)
add_subdirectory(service)
losae_executable(NAME losae-fleet INSTALL SOURCES main.cc
                 DEPS losae::fleet_service losae::runtime losae::config losae::logging)
