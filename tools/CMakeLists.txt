add_subdirectory(losae)
add_subdirectory(health_probe)
