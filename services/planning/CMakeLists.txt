add_subdirectory(core)
add_subdirectory(service)
losae_executable(NAME losae-planning INSTALL SOURCES main.cc
                 DEPS losae::planning_service losae::runtime losae::config losae::logging)
add_subdirectory(testing)
