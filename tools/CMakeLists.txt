add_subdirectory(losae)
add_subdirectory(health_probe)
add_subdirectory(fake_llm)
add_subdirectory(eval)
