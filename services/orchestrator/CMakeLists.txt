add_subdirectory(core)
add_subdirectory(service)
losae_executable(NAME losae-orchestrator INSTALL SOURCES main.cc
                 DEPS losae::orchestrator_service losae::runtime losae::config losae::logging)
