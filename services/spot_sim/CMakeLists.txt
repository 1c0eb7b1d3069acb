add_subdirectory(render)
add_subdirectory(core)
add_subdirectory(service)
losae_executable(NAME losae-spot-sim INSTALL SOURCES main.cc
                 DEPS losae::sim_service losae::runtime losae::config losae::logging losae::world)
