add_subdirectory(testing)
add_subdirectory(common)
add_subdirectory(integration)
add_subdirectory(tools)
