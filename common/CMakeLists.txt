add_subdirectory(logging)
add_subdirectory(config)
add_subdirectory(world)
add_subdirectory(runtime)
