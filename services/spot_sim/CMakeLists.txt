add_subdirectory(render)
add_subdirectory(core)
