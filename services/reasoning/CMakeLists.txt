add_subdirectory(core)
add_subdirectory(service)
add_subdirectory(tools)
losae_executable(NAME losae-reasoning INSTALL SOURCES main.cc
                 DEPS losae::reasoning_service losae::runtime losae::config losae::logging)
